# node first, so the check meets the violation through the chain node -> codec -> plant.
add_library(node STATIC node.cpp)
add_library(codec STATIC node.cpp)
target_link_libraries(node PUBLIC codec)
if(LINK_SIM)
  target_link_libraries(codec PRIVATE plant)
endif()
