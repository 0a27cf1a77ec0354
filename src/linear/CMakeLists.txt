twip_add_layer(linear DEPS twip::drive)
