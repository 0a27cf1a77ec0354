twip_add_layer(control DEPS twip::linear)
