twip_add_layer(numerics DEPS Eigen3::Eigen)
# Never fuse a*b + c into one rounding (the SIMD lanes round as the scalar code does; docs/
# performance.md): also in every program that compiles these headers.
target_compile_options(twip_numerics INTERFACE -ffp-contract=off)
