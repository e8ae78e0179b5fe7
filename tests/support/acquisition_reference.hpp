#pragma once
// The independent check of the responder's acquisition maximiser (issue 3): the best of a
// dense 201 x 201 grid on [0, 1]^2, polished by NLopt (BOBYQA, derivative-free, bounded) from
// the best grid points. Slow and allocating on purpose: it shares no code with the maximiser,
// only the GP's posterior, which is itself checked against a dense reference.

#include <cstddef>

#include "algorithms/bo/acquisition.hpp"

namespace erm::test {

struct ReferenceMaximum {
  bo::ActionPoint at{};
  double value = 0.0;
  double range = 0.0;  // max - min of the acquisition over the grid: the scale of "close"
};

// UCB(a) = -mu(a) + sqrt(beta sigma^2(a)) from the GP's single-point latent posterior.
double reference_ucb(const bo::ResponseGp& gp, double beta, const bo::ActionPoint& a);

ReferenceMaximum reference_maximum(bo::ResponseGp& gp, double beta, std::size_t grid_points_per_axis = 201,
                                   std::size_t polish_starts = 8);

}  // namespace erm::test
