twip_add_layer(scenario DEPS twip::sim PRIVATE_DEPS tomlplusplus::tomlplusplus)
