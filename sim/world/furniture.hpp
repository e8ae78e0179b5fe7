#pragma once
// The street furniture of the nominal world: buildings lining both sides of the road with gaps,
// lamp posts on the sidewalks, trees on the verges. Nothing of the obstacles' kinds or colours.
// Laid out once by a seeded generator that rejects anything touching the road band (lanes and
// kerbs) or another object, so the layout is fixed by the seed alone.

#include <cstdint>
#include <vector>

#include "sim/geometry/circle.hpp"
#include "sim/geometry/oriented_box.hpp"
#include "sim/geometry/ray.hpp"
#include "sim/world/colour.hpp"
#include "sim/world/road_loop.hpp"

namespace erm::sim {

struct Building {
  Box3 box;  // on the ground, z from 0
  Rgb colour;
};

struct Pole {  // a lamp post
  Cylinder3 cylinder;
  Rgb colour;
};

struct Tree {
  Cylinder3 trunk;
  Cylinder3 crown;  // a squat cylinder on top of the trunk, wider than it
  Rgb trunk_colour;
  Rgb crown_colour;

  // The widest part seen from above: what must not overlap anything else.
  Circle2 footprint() const noexcept { return {crown.centre, crown.radius_m}; }
};

struct Furniture {
  std::vector<Building> buildings;
  std::vector<Pole> poles;
  std::vector<Tree> trees;
};

Furniture place_furniture(const RoadLoop& road, std::uint32_t seed);

}  // namespace erm::sim
