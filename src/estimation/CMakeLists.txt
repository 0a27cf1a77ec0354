twip_add_layer(estimation DEPS twip::model)
