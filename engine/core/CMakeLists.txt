bsvr_module(NAME bsvr_core)
# glm and spdlog types appear in the public headers, so they are PUBLIC.
target_link_libraries(bsvr_core PUBLIC glm::glm spdlog::spdlog fmt::fmt Threads::Threads)
target_compile_definitions(bsvr_core PUBLIC GLM_ENABLE_EXPERIMENTAL
                           BSVR_VERSION="${PROJECT_VERSION}")
