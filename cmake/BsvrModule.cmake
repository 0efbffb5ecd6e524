# bsvr_module(NAME <target> DEPS <bsvr targets...>)
# A module is one static library: public headers in include/bsvr/<module>/, sources in src/.
# DEPS lists the bsvr modules it may use; tests/layering checks the includes against these lists,
# which are written to ${PROJECT_BINARY_DIR}/module_deps/<target>.txt.
function(bsvr_module)
  cmake_parse_arguments(M "" "NAME" "DEPS;SOURCES" ${ARGN})
  if(NOT M_SOURCES)
    file(GLOB_RECURSE M_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
  endif()
  add_library(${M_NAME} STATIC ${M_SOURCES})
  add_library(bsvr::${M_NAME} ALIAS ${M_NAME})
  target_include_directories(${M_NAME} PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include"
                                        PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
  target_compile_options(${M_NAME} PRIVATE -Wall -Wextra -Wpedantic)
  set_target_properties(${M_NAME} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  if(M_DEPS)
    target_link_libraries(${M_NAME} PUBLIC ${M_DEPS})
  endif()
  file(RELATIVE_PATH rel "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}")
  string(REPLACE ";" " " deps_str "${M_DEPS}")
  file(WRITE "${PROJECT_BINARY_DIR}/module_deps/${M_NAME}.txt" "${rel}\n${deps_str}\n")
endfunction()
