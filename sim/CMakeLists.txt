# The vehicle simulator (issue 4), bottom-up: geometry, then the vehicle model.
add_subdirectory(geometry)
add_subdirectory(vehicle)
