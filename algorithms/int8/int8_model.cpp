#include "algorithms/int8/int8_model.hpp"

namespace erm::int8 {

std::size_t weights_per_channel(const LayerShape& layer) noexcept {
  return layer.weight_count() / static_cast<std::size_t>(layer.out_channels());
}

std::size_t weight_index(const LayerShape& layer, int channel, std::size_t k) noexcept {
  const auto c = static_cast<std::size_t>(channel);
  if (layer.kind != LayerKind::deconv) return c * weights_per_channel(layer) + k;
  // [in, out, kH, kW]: the channel's weights are W[i, c, :, :] for every input i.
  const std::size_t area = static_cast<std::size_t>(layer.conv.kernel * layer.conv.kernel);
  const std::size_t in = k / area, tap = k % area;
  return (in * static_cast<std::size_t>(layer.conv.out_channels) + c) * area + tap;
}

}  // namespace erm::int8
