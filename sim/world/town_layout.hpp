#pragma once
// The nominal town's data: the loop's pieces, where locations A-E lie on it, and the seed of
// its street furniture. Built into the code, not read at run time, so the nominal world is the
// same in every run, test and data set. The sketch is in sim/world/README.md.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sim/world/road_piece_spec.hpp"

namespace erm::sim::town_layout {

// Two straights of the loop, one running east and one south-south-west, have their lengths
// solved so that the loop closes; the remaining pieces are as listed in town_layout.cpp.
std::vector<PieceSpec> loop_pieces();

// A location is a distance into one piece of the loop, travelled towards increasing s.
struct LocationSpec {
  char id;
  std::size_t piece;
  double into_piece_m;
};
inline constexpr std::array<LocationSpec, 5> kLocations{{
    {'A', 0, 120.0},   // the first straight (east), 120 m in
    {'B', 10, 150.0},  // the long straight heading south-south-west, 150 m in
    {'C', 6, 90.0},    // the straight heading north-west, 90 m in
    {'D', 5, 60.0},    // the R = 90 m left curve, 60 m in (of 141 m)
    {'E', 13, 50.0},   // the R = 35 m left curve closing the loop, 50 m in (of 92 m)
}};

// Seed of the furniture layout: part of the map, not of a run.
inline constexpr std::uint32_t kFurnitureSeed = 0x5eed7041u;

}  // namespace erm::sim::town_layout
