# Plain 2-D/3-D geometry for the world, the renderer and collision checks: no heap, noexcept.
add_library(erm_sim_geometry STATIC oriented_box.cpp circle.cpp ray.cpp road_piece.cpp)
erm_target_defaults(erm_sim_geometry)
