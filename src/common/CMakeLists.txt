twip_add_layer(common)
