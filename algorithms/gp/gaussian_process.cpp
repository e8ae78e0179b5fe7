// The one compiled instantiation of the tick-path GP: N <= 30 points over the 2-D action.
#include "algorithms/gp/gaussian_process.ipp"

namespace erm::gp {

template class GaussianProcess<30, 2>;

}  // namespace erm::gp
