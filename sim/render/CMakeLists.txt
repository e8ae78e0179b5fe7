# The camera: a ray-casting software renderer of the town and the obstacle into the 64x64x3
# frame the VAE sees. erm_cli only for to_rgb_image (PNG output, host-side); erm_scenario only
# for turning a scenario's obstacle into world-frame primitives.
add_library(erm_render STATIC camera.cpp lighting.cpp renderer.cpp obstacle_primitives.cpp
                              frame_png.cpp frame_detail.cpp)
erm_target_defaults(erm_render)
target_link_libraries(erm_render PUBLIC erm_world erm_sim_geometry erm_hal_types erm_base erm_cli
                                        erm_scenario)
