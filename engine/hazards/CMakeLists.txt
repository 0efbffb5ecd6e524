bsvr_module(NAME bsvr_hazards DEPS bsvr_core)
# Eigen solves the small constrained least-squares problem of the baseline correction; it stays private.
find_package(Eigen3 REQUIRED NO_MODULE)
target_link_libraries(bsvr_hazards PRIVATE Eigen3::Eigen)
