bsvr_module(NAME bsvr_render DEPS bsvr_core)

# GL, GLFW and OSMesa stay private to this module. libGL is deliberately not linked: GLFW dlopens it,
# and the renderer reaches every GL function through a table filled from the context's
# getProcAddress, so offscreen (OSMesa) and windowed (GLX) contexts can live in one process.
find_package(glfw3 3.3 REQUIRED)
pkg_check_modules(BSVR_OSMESA REQUIRED IMPORTED_TARGET osmesa)
target_link_libraries(bsvr_render PRIVATE glfw PkgConfig::BSVR_OSMESA)

# Shaders live in shaders/*.vert|*.frag and are embedded as string literals at build time.
file(GLOB BSVR_SHADER_FILES CONFIGURE_DEPENDS
     "${PROJECT_SOURCE_DIR}/shaders/*.vert" "${PROJECT_SOURCE_DIR}/shaders/*.frag")
string(REPLACE ";" "|" BSVR_SHADER_ARG "${BSVR_SHADER_FILES}")
set(BSVR_SHADER_CPP "${CMAKE_CURRENT_BINARY_DIR}/generated/ShaderSources.cpp")
add_custom_command(
  OUTPUT "${BSVR_SHADER_CPP}"
  COMMAND "${CMAKE_COMMAND}" "-DOUTPUT=${BSVR_SHADER_CPP}" "-DSHADERS=${BSVR_SHADER_ARG}"
          -P "${CMAKE_CURRENT_SOURCE_DIR}/EmbedShaders.cmake"
  DEPENDS ${BSVR_SHADER_FILES} "${CMAKE_CURRENT_SOURCE_DIR}/EmbedShaders.cmake"
  COMMENT "Embedding GLSL shaders"
  VERBATIM)
target_sources(bsvr_render PRIVATE "${BSVR_SHADER_CPP}")
