add_library(plant STATIC plant.cpp)
