# Benchmarks: bsvr against a peer system on the same data, in the same run (see bench/run.sh).

# bench_render_points: N coloured points at 1280x720, bsvr (OSMesa/llvmpipe) against VTK 9.1 (X/GLX
# llvmpipe, so it runs under xvfb-run). libGL is linked before the renderer's libOSMesa so that VTK's
# direct gl* calls bind to libGL; bsvr never calls gl* symbols directly (it uses a function table).
find_package(VTK COMPONENTS CommonCore CommonDataModel RenderingCore RenderingOpenGL2 QUIET)
find_package(OpenGL QUIET)
add_executable(bench_render_points RenderPointsBench.cpp)
if(VTK_FOUND AND TARGET OpenGL::GL)
  target_link_libraries(bench_render_points PRIVATE OpenGL::GL ${VTK_LIBRARIES})
  target_compile_definitions(bench_render_points PRIVATE BSVR_BENCH_WITH_VTK=1)
  vtk_module_autoinit(TARGETS bench_render_points MODULES ${VTK_LIBRARIES})
else()
  message(STATUS "bench_render_points: VTK 9 not found, the peer comparison is left out")
endif()
target_link_libraries(bench_render_points PRIVATE bsvr_render benchmark::benchmark)

# bench_route_capture: route generation (Willow map, sample office) and the simulated ARC's sensor
# rates. No peer: issue 3 asks for the absolute numbers.
add_executable(bench_route_capture RouteCaptureBench.cpp)
target_link_libraries(bench_route_capture PRIVATE bsvr_mapping_capture bsvr_mapping_route bsvr_sim bsvr_building bsvr_io benchmark::benchmark)
target_compile_definitions(bench_route_capture PRIVATE BSVR_EXTERNAL_DATA_DIR="${BSVR_EXTERNAL_DATA}"
                           BSVR_SOURCE_DIR="${PROJECT_SOURCE_DIR}" BSVR_BINARY_DIR="${PROJECT_BINARY_DIR}")
