twip_add_layer(io DEPS twip::scenario twip::analysis nlohmann_json::nlohmann_json)
