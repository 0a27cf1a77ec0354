twip_add_layer(analysis DEPS twip::sim)
