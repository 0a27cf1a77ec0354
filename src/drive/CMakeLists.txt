twip_add_layer(drive DEPS twip::model)
