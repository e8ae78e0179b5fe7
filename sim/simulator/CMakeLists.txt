# The step API with the camera: an episode plus the renderer (state, action -> state, image,
# events). Kept apart so that erm_episode never depends on rendering.
add_library(erm_simulator STATIC simulator.cpp)
erm_target_defaults(erm_simulator)
target_link_libraries(erm_simulator PUBLIC erm_episode erm_render erm_hal_types)
