# The town map: road loop, ground bands, street furniture and its index, locations A-E.
add_library(erm_world STATIC road_loop.cpp town_layout.cpp ground.cpp ground_grid.cpp colour.cpp furniture.cpp
                             object_index.cpp locations.cpp town_map.cpp)
erm_target_defaults(erm_world)
target_link_libraries(erm_world PUBLIC erm_sim_geometry erm_hal_types)
