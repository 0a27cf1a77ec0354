twip_add_layer(numerics DEPS Eigen3::Eigen)
