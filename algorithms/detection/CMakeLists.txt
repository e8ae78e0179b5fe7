# Reconstruction error e_t and the quadratic-extrapolation emergency detector.
add_library(erm_detection STATIC reconstruction_error.cpp quadratic_fit.cpp emergency_detector.cpp)
erm_target_defaults(erm_detection)
target_link_libraries(erm_detection PUBLIC erm_base)
