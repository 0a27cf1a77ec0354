twip_add_layer(sweep DEPS twip::io Threads::Threads PRIVATE_DEPS tomlplusplus::tomlplusplus)
