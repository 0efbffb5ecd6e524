# engine/physics: rigid-body world (physics::World) implemented with Bullet 3 (double-precision build:
# building-scale coordinates and millimetre slips, and the kinematic ground's pose stays exact).
# Bullet and its extras (HACD) are only included under engine/physics/src/bullet/.
bsvr_module(NAME bsvr_physics DEPS bsvr_core)

pkg_check_modules(BSVR_BULLET64 REQUIRED IMPORTED_TARGET bullet-float64)
find_library(BSVR_HACD64_LIBRARY NAMES HACD-float64 REQUIRED)
target_link_libraries(bsvr_physics PRIVATE PkgConfig::BSVR_BULLET64 ${BSVR_HACD64_LIBRARY})
