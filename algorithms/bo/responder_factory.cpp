#include "algorithms/bo/responder_factory.hpp"

#include "algorithms/bo/baseline_responders.hpp"

namespace erm::bo {

std::unique_ptr<Responder> make_responder(const std::string& name, std::uint64_t seed,
                                          const ResponderConfig& bo_config) {
  if (name == "bo") {
    ResponderConfig config = bo_config;
    config.seed = seed;
    auto responder = std::make_unique<GpUcbResponder>();
    if (responder->configure(config) != base::Status::ok) return nullptr;
    return responder;
  }
  if (name == "random") return std::make_unique<RandomResponder>(seed);
  if (name == "none") return std::make_unique<NoActionResponder>();
  if (name == "brake") return std::make_unique<FullBrakeResponder>();
  return nullptr;
}

}  // namespace erm::bo
