// The int8 VAE: TFLite's fixed-point primitives against exact arithmetic, every GEMM kernel
// bit-exact with the scalar reference (the VAE's shapes, odd shapes, full-range operands), and
// the whole int8 network against an independent, naive integer implementation written here in
// PyTorch's layouts. No heap allocation per frame.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "algorithms/int8/epilogue.hpp"
#include "algorithms/int8/gemm.hpp"
#include "algorithms/int8/int8_vae.hpp"
#include "algorithms/int8/quantizer.hpp"
#include "algorithms/vae/float_vae.hpp"
#include "algorithms/vae/parameters.hpp"
#include "hal/base/split_mix.hpp"
#include "tests/support/alloc_counter.hpp"

using namespace erm;
using namespace erm::int8;

namespace {

std::size_t sz(int v) { return static_cast<std::size_t>(v); }

std::vector<hal::Image> test_frames(int count, std::uint64_t seed) {
  std::vector<hal::Image> frames(sz(count));
  base::SplitMix64 rng(seed);
  for (auto& f : frames)
    for (std::size_t r = 0; r < 64; ++r)
      for (std::size_t c = 0; c < 64; ++c)
        for (std::size_t ch = 0; ch < 3; ++ch)
          f.at(r, c, ch) = static_cast<std::uint8_t>((r < 30 ? 150 + ch * 30 : 80 + (c * 7 + r) % 40) + rng.next() % 8);
  return frames;
}

std::vector<const unsigned char*> pointers(const std::vector<hal::Image>& frames) {
  std::vector<const unsigned char*> p;
  for (const auto& f : frames) p.push_back(f.pixels.data());
  return p;
}

const QuantizeResult& quantized_untrained() {
  static const QuantizeResult result = [] {
    std::vector<float> params(vae::kParameterCount);
    vae::initialise_parameters(params, 3);
    const auto frames = test_frames(16, 5);
    return quantize(params, pointers(frames));
  }();
  return result;
}

// The int8 network written the obvious way, in PyTorch's layouts (CHW, [out, in, kH, kW],
// [in, out, kH, kW]), on int8 values: the definition the optimised path must reproduce.
std::vector<std::uint8_t> naive_int8_reconstruction(const Int8Model& m, const hal::Image& frame) {
  std::vector<std::int32_t> x(vae::kImageValues);  // int8 values, CHW
  for (std::size_t c = 0; c < 3; ++c)
    for (std::size_t p = 0; p < 4096; ++p) x[c * 4096 + p] = frame.pixels[p * 3 + c] - 128;
  for (std::size_t l = 0; l < kLayerCount; ++l) {
    const LayerShape& s = kLayers[l];
    const Int8Layer& q = m.layers[l];
    const std::int32_t zp_in = m.input_of(l).zero_point, zp = q.output.zero_point;
    const std::int32_t lo = s.relu ? zp : -128;
    std::vector<std::int32_t> acc;
    if (s.kind == LayerKind::dense) {
      const int in = s.dense.in_features, out = s.dense.out_features;
      acc.assign(sz(out), 0);
      for (int o = 0; o < out; ++o) {
        acc[sz(o)] = q.bias[sz(o)];
        for (int i = 0; i < in; ++i) acc[sz(o)] += q.weights[sz(o * in + i)] * (x[sz(i)] - zp_in);
      }
      for (int o = 0; o < out; ++o) acc[sz(o)] = requantize(acc[sz(o)], q.multipliers[sz(o)], zp, lo, 127);
    } else {
      const auto& g = s.conv;
      const int k = g.kernel, st = g.stride, ni = g.in_size, no = g.out_size;
      acc.assign(sz(g.out_channels * no * no), 0);
      for (int o = 0; o < g.out_channels; ++o)
        for (int p = 0; p < no * no; ++p) acc[sz(o * no * no + p)] = q.bias[sz(o)];
      for (int i = 0; i < g.in_channels; ++i)
        for (int o = 0; o < g.out_channels; ++o)
          for (int ky = 0; ky < k; ++ky)
            for (int kx = 0; kx < k; ++kx) {
              if (!g.transposed) {
                const std::int32_t w = q.weights[sz(((o * g.in_channels + i) * k + ky) * k + kx)];
                for (int y = 0; y < no; ++y)
                  for (int xx = 0; xx < no; ++xx)
                    acc[sz((o * no + y) * no + xx)] += w * (x[sz((i * ni + st * y + ky) * ni + st * xx + kx)] - zp_in);
              } else {
                const std::int32_t w = q.weights[sz(((i * g.out_channels + o) * k + ky) * k + kx)];
                for (int y = 0; y < ni; ++y)
                  for (int xx = 0; xx < ni; ++xx)
                    acc[sz((o * no + st * y + ky) * no + st * xx + kx)] += w * (x[sz((i * ni + y) * ni + xx)] - zp_in);
              }
            }
      for (int o = 0; o < g.out_channels; ++o)
        for (int p = 0; p < no * no; ++p)
          acc[sz(o * no * no + p)] = requantize(acc[sz(o * no * no + p)], q.multipliers[sz(o)], zp, lo, 127);
    }
    x = std::move(acc);
  }
  std::vector<std::uint8_t> recon(vae::kImageValues);
  for (std::size_t c = 0; c < 3; ++c)
    for (std::size_t p = 0; p < 4096; ++p) recon[p * 3 + c] = m.sigmoid_table[sz(x[c * 4096 + p] + 128)];
  return recon;
}

}  // namespace

TEST_CASE("fixed-point primitives: TFLite's rounding, against exact arithmetic", "[int8]") {
  CHECK(saturating_rounding_doubling_high_mul(INT32_MIN, INT32_MIN) == INT32_MAX);
  CHECK(rounding_divide_by_pot(5, 1) == 3);    // 2.5 -> 3
  CHECK(rounding_divide_by_pot(-5, 1) == -3);  // -2.5 -> -3: half away from zero
  CHECK(rounding_divide_by_pot(4, 1) == 2);
  CHECK(rounding_divide_by_pot(-7, 2) == -2);  // -1.75
  CHECK(rounding_divide_by_pot(123, 0) == 123);
  base::SplitMix64 rng(1);
  for (int n = 0; n < 20000; ++n) {
    const double real = std::exp(-12.0 * rng.uniform());  // (6e-6, 1]
    const QuantizedMultiplier m = quantize_multiplier(real);
    REQUIRE(m.multiplier >= (1 << 30));
    CHECK(std::ldexp(static_cast<double>(m.multiplier), m.shift - 31) == Approx(real).epsilon(1e-9));
    const auto x = static_cast<std::int32_t>(static_cast<std::int64_t>(rng.next() % (1u << 26)) - (1 << 25));
    const double exact = static_cast<double>(x) * std::ldexp(static_cast<double>(m.multiplier), m.shift - 31);
    // Two roundings (the doubling high multiply, then the shift): within one step of exact.
    CHECK(std::abs(multiply_by_quantized_multiplier(x, m) - exact) <= 1.0);
  }
  CHECK(quantize_multiplier(0.0).multiplier == 0);
  CHECK(requantize(1000, quantize_multiplier(0.5), 3, -128, 127) == 127);
  CHECK(requantize(-1000, quantize_multiplier(0.01), 0, -5, 127) == -5);
}

TEST_CASE("the vectorised requantisation equals requantize() bit for bit", "[int8]") {
  base::SplitMix64 rng(17);
  constexpr std::size_t n = 4096;
  std::vector<std::int32_t> acc(n), bias(n), mult(n), left(n), right(n);
  std::vector<QuantizedMultiplier> m(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double real = std::exp(-14.0 * rng.uniform()) * (k % 7 == 0 ? 40.0 : 1.0);  // some left shifts
    m[k] = quantize_multiplier(real);
    mult[k] = m[k].multiplier;
    left[k] = m[k].shift > 0 ? m[k].shift : 0;
    right[k] = m[k].shift > 0 ? 0 : -m[k].shift;
    const int span = left[k] > 0 ? 1 << (24 - left[k]) : 1 << 24;  // keep the left shift in range
    acc[k] = static_cast<std::int32_t>(rng.next() % static_cast<std::uint64_t>(2 * span)) - span;
    bias[k] = static_cast<std::int32_t>(rng.next() % 2001) - 1000;
  }
  acc[1] = 0;
  acc[2] = -1;
  for (const std::int32_t zero_point : {-128, -3, 0, 77}) {
    std::vector<std::uint8_t> got(n);
    requantize_channels(acc.data(), {bias.data(), mult.data(), left.data(), right.data()}, zero_point, -128, n, got.data());
    for (std::size_t k = 0; k < n; ++k)
      REQUIRE(got[k] == static_cast<std::uint8_t>(requantize(acc[k] + bias[k], m[k], zero_point, -128, 127) + 128));
    requantize_channels(acc.data(), {bias.data(), mult.data(), left.data(), right.data()}, zero_point, zero_point, n, got.data());
    for (std::size_t k = 0; k < n; ++k)  // as after a ReLU: clamped at the zero point
      REQUIRE(got[k] == static_cast<std::uint8_t>(requantize(acc[k] + bias[k], m[k], zero_point, zero_point, 127) + 128));
  }
}

TEST_CASE("every GEMM kernel is bit-exact with the reference", "[int8][gemm]") {
  struct Shape {
    int rows, cols, depth;
  };
  std::vector<Shape> shapes;
  for (const auto& l : kLayers) {  // the VAE's own GEMMs (deconvs: one input row)
    if (l.kind == LayerKind::conv) shapes.push_back({l.conv.out_pixels(), l.conv.out_channels, l.conv.patch_size()});
    if (l.kind == LayerKind::dense) shapes.push_back({1, l.dense.out_features, l.dense.in_features});
    if (l.kind == LayerKind::deconv) shapes.push_back({l.conv.in_size, l.conv.patch_size(), l.conv.in_channels});
  }
  base::SplitMix64 rng(7);
  for (int n = 0; n < 40; ++n)  // odd sizes: every row and panel tail
    shapes.push_back({1 + static_cast<int>(rng.next() % 9), 1 + static_cast<int>(rng.next() % 70),
                      4 * (1 + static_cast<int>(rng.next() % 50))});
  for (const KernelIsa isa : {KernelIsa::avx2, KernelIsa::avx512_vnni, KernelIsa::neon, KernelIsa::neon_dotprod}) {
    if (!isa_supported(isa)) {
      WARN("kernel " << to_string(isa) << " not supported here: not tested on this machine");
      continue;
    }
    const GemmKernel& kernel = gemm_kernel(isa);
    // Full-range weights, and the quantiser's symmetric ones (never -128: NEON's faster path).
    for (const Shape& s : shapes)
      for (const bool symmetric : {false, true}) {
        INFO(to_string(isa) << " rows " << s.rows << " cols " << s.cols << " depth " << s.depth << " symmetric " << symmetric);
        std::vector<std::uint8_t> a(sz(s.rows * s.depth));
        std::vector<std::int8_t> b(sz(s.cols * s.depth));
        // The whole range, with the extremes forced in: the activations' 0 is int8 -128.
        for (auto& v : a) v = static_cast<std::uint8_t>(rng.next());
        for (auto& v : b) v = static_cast<std::int8_t>(static_cast<std::uint8_t>(rng.next()));
        if (symmetric) std::replace(b.begin(), b.end(), std::int8_t{-128}, std::int8_t{-127});
        a[0] = 255;
        a.back() = 0;
        b[0] = symmetric ? -127 : -128;
        b.back() = 127;
        // Where products paired in int16 would overflow: x = w = -128 at k and k + 8 of a 16-step.
        if (!symmetric && s.depth >= 16) {
          a[0] = a[8] = 0;
          b[0] = b[8] = -128;
        }
        std::vector<std::int8_t> packed(kernel.packed_size(s.cols, s.depth));
        kernel.pack(b.data(), s.cols, s.depth, packed.data());
        std::vector<std::int32_t> want(sz(s.rows * s.cols)), got(want.size(), -1);
        reference_kernel().gemm(a.data(), sz(s.depth), b.data(), s.rows, s.cols, s.depth, want.data(), sz(s.cols));
        kernel.gemm(a.data(), sz(s.depth), packed.data(), s.rows, s.cols, s.depth, got.data(), sz(s.cols));
        REQUIRE(got == want);
      }
  }
}

TEST_CASE("the int8 network equals a naive integer implementation bit for bit, on every kernel", "[int8]") {
  const Int8Model& model = quantized_untrained().model;
  const auto frames = test_frames(3, 11);
  for (const KernelIsa isa :
       {KernelIsa::reference, KernelIsa::avx2, KernelIsa::avx512_vnni, KernelIsa::neon, KernelIsa::neon_dotprod}) {
    if (!isa_supported(isa)) continue;
    INFO(to_string(isa));
    auto vae_int8 = std::make_unique<Int8Vae>(model, isa);
    for (const auto& frame : frames) {
      const auto e = vae_int8->reconstruction_error(frame);
      REQUIRE(e.ok());
      const auto naive = naive_int8_reconstruction(model, frame);
      REQUIRE(std::vector<std::uint8_t>(vae_int8->reconstruction().begin(), vae_int8->reconstruction().end()) == naive);
    }
  }
}

TEST_CASE("int8 inference allocates nothing per frame", "[int8]") {
  auto vae_int8 = std::make_unique<Int8Vae>(quantized_untrained().model);
  const auto frames = test_frames(2, 13);
  REQUIRE(vae_int8->reconstruction_error(frames[0]).ok());
  erm::test::AllocationScope scope;
  for (int k = 0; k < 10; ++k) REQUIRE(vae_int8->reconstruction_error(frames[sz(k % 2)]).ok());
  CHECK(scope.allocations() == 0);
  {
    erm::test::AllocationScope control;  // positive control: preparing a model allocates
    auto another = std::make_unique<Int8Vae>(quantized_untrained().model, KernelIsa::reference);
    CHECK(control.allocations() > 0);
  }
}

TEST_CASE("quantisation follows the scheme and tracks the float model", "[int8]") {
  const QuantizeResult& r = quantized_untrained();
  for (std::size_t l = 0; l < kLayerCount; ++l) {
    INFO("layer " << l);
    const Int8Layer& q = r.model.layers[l];
    if (kLayers[l].relu) CHECK(q.output.zero_point == -128);
    CHECK(q.output.scale > 0.0f);
    CHECK(*std::min_element(q.weights.begin(), q.weights.end()) >= -127);
    for (const auto& m : q.multipliers) CHECK((m.multiplier == 0 || m.multiplier >= (1 << 30)));
  }
  std::vector<float> params(vae::kParameterCount);
  vae::initialise_parameters(params, 3);
  auto float_vae = std::make_unique<vae::FloatVae>(params);
  auto vae_int8 = std::make_unique<Int8Vae>(r.model);
  for (const auto& frame : test_frames(4, 5)) {  // frames from the calibration set
    const double ef = float_vae->reconstruction_error(frame).value();
    const double ei = vae_int8->reconstruction_error(frame).value();
    CHECK(std::abs(ei - ef) / ef < 0.05);
    const auto mu = vae_int8->mu();
    for (std::size_t j = 0; j < mu.size(); ++j) CHECK(std::abs(mu[j] - float_vae->mu()[j]) < 0.05);
  }
}
