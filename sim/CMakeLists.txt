# The vehicle simulator (issue 4), bottom-up: geometry, the vehicle model, the town map, the
# scenarios, the camera, the autopilot, the episode runner, the step API with the camera
# (simulator), the vehicle behind a CAN node (plant), and the erm-sim host tool.
add_subdirectory(geometry)
add_subdirectory(vehicle)
add_subdirectory(world)
add_subdirectory(scenario)
add_subdirectory(render)
add_subdirectory(autopilot)
add_subdirectory(episode)
add_subdirectory(simulator)
add_subdirectory(plant)
add_subdirectory(dataset)
add_subdirectory(experiment)
add_subdirectory(tools)
