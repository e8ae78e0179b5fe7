# Reconstruction error e_t (whole frame, or a region such as the corridor ahead) and the
# emergency detector: the paper's quadratic extrapolation and the rules beyond it.
add_library(erm_detection STATIC reconstruction_error.cpp quadratic_fit.cpp emergency_detector.cpp corridor.cpp nominal_baseline.cpp)
erm_target_defaults(erm_detection)
target_link_libraries(erm_detection PUBLIC erm_base erm_hal_types)
