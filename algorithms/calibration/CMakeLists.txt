# ULe calibration: distributions of the nominal reconstruction errors, their maximum-likelihood
# fits, and the rho one-sided limit. Host-side (allocates); the firmware only reads the number.
add_library(erm_calibration STATIC
  block_maxima.cpp
  burr.cpp
  distribution.cpp
  empirical.cpp
  lognormal.cpp
  mle_fit.cpp
  normal.cpp
  params.cpp
  threshold.cpp)
erm_target_defaults(erm_calibration)
# Debian's NLoptConfig.cmake exports only NLopt::nlopt; nlopt.hpp is a header-only wrapper over it.
target_link_libraries(erm_calibration PUBLIC erm_base PRIVATE NLopt::nlopt)
