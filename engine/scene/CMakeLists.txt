bsvr_module(NAME bsvr_scene DEPS bsvr_core bsvr_io)
# nlohmann-json: targets.json and scene.json, private.
target_link_libraries(bsvr_scene PRIVATE nlohmann_json::nlohmann_json)
