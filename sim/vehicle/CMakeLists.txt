# Kinematic bicycle model of the ego car with first-order actuator lags.
add_library(erm_vehicle STATIC vehicle_params.cpp vehicle_model.cpp)
erm_target_defaults(erm_vehicle)
target_link_libraries(erm_vehicle PUBLIC erm_sim_geometry erm_hal_types)
