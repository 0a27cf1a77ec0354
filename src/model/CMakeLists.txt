twip_add_layer(model DEPS twip::common twip::numerics)
