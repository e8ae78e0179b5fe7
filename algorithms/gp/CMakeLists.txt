# Gaussian process of the BO responder (tick path: inline storage, no Eigen; its bounded MAP
# fit, gp_tick_fit.hpp, is header-only on top of it) and, separately, its offline
# hyperparameter fit (Eigen + NLopt, may allocate), the tick fit's reference.
add_library(erm_gp STATIC gaussian_process.cpp kernels.cpp)
erm_target_defaults(erm_gp)
target_link_libraries(erm_gp PUBLIC erm_base)
# The kernels take sqrt of squared distances, never negative, so errno is never set: without
# the errno path sqrt is one instruction (measured: the 64-candidate scan 27 -> 17 us).
# Nothing here reads floating-point exception flags; without -fno-trapping-math GCC keeps the
# compare-and-select of the kernels as branches and will not vectorise the candidate loops.
target_compile_options(erm_gp PRIVATE -fno-math-errno -fno-trapping-math)

add_library(erm_gp_fit STATIC gp_hyperparameters.cpp)
erm_target_defaults(erm_gp_fit)
target_link_libraries(erm_gp_fit PUBLIC erm_gp PRIVATE Eigen3::Eigen NLopt::nlopt)
