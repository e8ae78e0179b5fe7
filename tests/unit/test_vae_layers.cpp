// The VAE's layers and whole network against independent references: convolutions against
// their textbook sums (PyTorch's definitions of Conv2d and ConvTranspose2d), every backward
// pass against central finite differences in double precision.

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "algorithms/vae/layers.hpp"
#include "algorithms/vae/vae_network.hpp"
#include "hal/base/split_mix.hpp"

using namespace erm::vae;

namespace {

std::vector<double> random_values(std::size_t n, std::uint64_t seed, double scale = 1.0) {
  erm::base::SplitMix64 rng(seed);
  std::vector<double> v(n);
  for (auto& x : v) x = scale * (2.0 * rng.uniform() - 1.0);
  return v;
}

std::size_t sz(int v) { return static_cast<std::size_t>(v); }

// Conv2d: out[o][b][y][x] = bias[o] + sum W[o][i][ky][kx] in[i][b][s y + ky][s x + kx].
// ConvTranspose2d: out[o][b][s y + ky][s x + kx] += W[i][o][ky][kx] in[i][b][y][x], + bias[o].
std::vector<double> reference_conv(const ConvLayer& l, int batch, const std::vector<double>& w,
                                   const std::vector<double>& bias, const std::vector<double>& in) {
  const int k = l.kernel, s = l.stride, ni = l.in_size, no = l.out_size;
  std::vector<double> out(sz(l.out_channels * batch * no * no));
  auto in_at = [&](int c, int b, int y, int x) { return in[sz(((c * batch + b) * ni + y) * ni + x)]; };
  auto out_at = [&](int c, int b, int y, int x) -> double& { return out[sz(((c * batch + b) * no + y) * no + x)]; };
  for (int o = 0; o < l.out_channels; ++o)
    for (int b = 0; b < batch; ++b)
      for (int y = 0; y < no; ++y)
        for (int x = 0; x < no; ++x) out_at(o, b, y, x) = bias[sz(o)];
  for (int i = 0; i < l.in_channels; ++i)
    for (int o = 0; o < l.out_channels; ++o)
      for (int ky = 0; ky < k; ++ky)
        for (int kx = 0; kx < k; ++kx)
          for (int b = 0; b < batch; ++b) {
            if (!l.transposed) {
              const double wv = w[sz(((o * l.in_channels + i) * k + ky) * k + kx)];
              for (int y = 0; y < no; ++y)
                for (int x = 0; x < no; ++x) out_at(o, b, y, x) += wv * in_at(i, b, s * y + ky, s * x + kx);
            } else {
              const double wv = w[sz(((i * l.out_channels + o) * k + ky) * k + kx)];
              for (int y = 0; y < ni; ++y)
                for (int x = 0; x < ni; ++x) out_at(o, b, s * y + ky, s * x + kx) += wv * in_at(i, b, y, x);
            }
          }
  return out;
}

struct ConvRun {
  std::vector<double> out, col;
};

ConvRun run_conv(const ConvLayer& l, int batch, const std::vector<double>& w, const std::vector<double>& bias,
                 const std::vector<double>& in) {
  ConvRun r;
  r.out.resize(sz(l.out_channels * l.out_pixels() * batch));
  r.col.resize(sz(l.patch_size() * l.grid_pixels() * batch));
  conv_forward(l, batch, w.data(), bias.data(), in.data(), r.col.data(), r.out.data());
  return r;
}

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) s += a[k] * b[k];
  return s;
}

// The layers the tests run: odd sizes, both strides' edge cases (a convolution that leaves its
// last row unread, a transposed one that overlaps), and channel counts that are not powers of 2.
const ConvLayer kSmallConv{"t.conv", 3, 5, 4, 2, 11, 4, false};
const ConvLayer kSmallDeconv{"t.deconv", 4, 3, 5, 2, 3, 9, true};
const ConvLayer kPointDeconv{"t.deconv1x1", 6, 2, 5, 2, 1, 5, true};

}  // namespace

TEST_CASE("convolutions match their defining sums", "[vae][layers]") {
  for (const ConvLayer& l : {kSmallConv, kSmallDeconv, kPointDeconv, kEncoderConvs[1], kDecoderDeconvs[2]}) {
    INFO(l.name);
    REQUIRE(l.consistent());
    const int batch = 2;
    const auto w = random_values(l.weight_count(), 1);
    const auto bias = random_values(sz(l.out_channels), 2);
    const auto in = random_values(sz(l.in_channels * l.in_pixels() * batch), 3);
    const auto expected = reference_conv(l, batch, w, bias, in);
    const auto got = run_conv(l, batch, w, bias, in).out;
    REQUIRE(got.size() == expected.size());
    double worst = 0.0;
    for (std::size_t k = 0; k < got.size(); ++k) worst = std::max(worst, std::abs(got[k] - expected[k]));
    CHECK(worst < 1e-12);
  }
}

TEST_CASE("convolution gradients match finite differences", "[vae][layers]") {
  for (const ConvLayer& l : {kSmallConv, kSmallDeconv, kPointDeconv}) {
    INFO(l.name);
    const int batch = 2;
    auto w = random_values(l.weight_count(), 11);
    auto bias = random_values(sz(l.out_channels), 12);
    auto in = random_values(sz(l.in_channels * l.in_pixels() * batch), 13);
    // L = r . out for a fixed random r, so dL/dout = r.
    const auto r = random_values(sz(l.out_channels * l.out_pixels() * batch), 14);
    const auto forward = run_conv(l, batch, w, bias, in);
    std::vector<double> gw(w.size()), gb(bias.size()), gin(in.size());
    std::vector<double> gcol(forward.col.size());
    conv_backward(l, batch, w.data(), in.data(), forward.col.data(), r.data(), gw.data(), gb.data(), gcol.data(),
                  gin.data());
    const double h = 1e-6;
    auto check = [&](std::vector<double>& values, const std::vector<double>& analytic, const char* what) {
      INFO(what);
      for (std::size_t k = 0; k < values.size(); k += 1 + values.size() / 40) {
        const double keep = values[k];
        values[k] = keep + h;
        const double up = dot(r, run_conv(l, batch, w, bias, in).out);
        values[k] = keep - h;
        const double down = dot(r, run_conv(l, batch, w, bias, in).out);
        values[k] = keep;
        CHECK(analytic[k] == Approx((up - down) / (2 * h)).epsilon(1e-7).margin(1e-8));
      }
    };
    check(w, gw, "weight");
    check(bias, gb, "bias");
    check(in, gin, "input");
  }
}

TEST_CASE("dense layer forward and gradients", "[vae][layers]") {
  const DenseLayer l{"t.fc", 7, 5};
  const int batch = 3;
  auto w = random_values(l.weight_count(), 21);
  auto bias = random_values(5, 22);
  auto in = random_values(7 * 3, 23);
  const auto r = random_values(5 * 3, 24);
  auto run = [&] {
    std::vector<double> out(5 * 3);
    dense_forward(l, batch, w.data(), bias.data(), in.data(), out.data());
    return out;
  };
  const auto out = run();
  for (int o = 0; o < 5; ++o)
    for (int b = 0; b < batch; ++b) {
      double expected = bias[sz(o)];
      for (int i = 0; i < 7; ++i) expected += w[sz(o * 7 + i)] * in[sz(i * batch + b)];
      CHECK(out[sz(o * batch + b)] == Approx(expected).epsilon(1e-14));
    }
  std::vector<double> gw(w.size()), gb(bias.size()), gin(in.size());
  dense_backward(l, batch, w.data(), in.data(), r.data(), gw.data(), gb.data(), gin.data());
  const double h = 1e-6;
  for (auto* pair : {&w, &bias, &in}) {
    const auto& analytic = pair == &w ? gw : pair == &bias ? gb
                                                           : gin;
    for (std::size_t k = 0; k < pair->size(); ++k) {
      const double keep = (*pair)[k];
      (*pair)[k] = keep + h;
      const double up = dot(r, run());
      (*pair)[k] = keep - h;
      const double down = dot(r, run());
      (*pair)[k] = keep;
      CHECK(analytic[k] == Approx((up - down) / (2 * h)).epsilon(1e-7).margin(1e-8));
    }
  }
}

TEST_CASE("activations and their backward forms", "[vae][layers]") {
  std::vector<double> v{-2.0, -0.0, 0.5, 3.0};
  relu(v.data(), v.size());
  CHECK(v == std::vector<double>{0.0, 0.0, 0.5, 3.0});
  std::vector<double> g{1.0, 2.0, 3.0, 4.0};
  relu_backward(v.data(), g.data(), g.size());
  CHECK(g == std::vector<double>{0.0, 0.0, 3.0, 4.0});
  std::vector<double> s{0.0, 2.0, -40.0};
  sigmoid(s.data(), s.size());
  CHECK(s[0] == 0.5);
  CHECK(s[1] == Approx(1.0 / (1.0 + std::exp(-2.0))).epsilon(1e-15));
  CHECK(s[2] > 0.0);
}

TEST_CASE("whole-network gradient matches finite differences", "[vae][network]") {
  const int batch = 2;
  std::vector<double> memory(Workspace::plan(batch).end);
  VaeNetwork<double> net(batch, memory);
  // Parameters at PyTorch-like scale (uniform +-1/sqrt(fan_in) is what training starts from;
  // larger here so that every ReLU sees both signs and the sigmoid is not flat).
  std::vector<double> params(kParameterCount);
  erm::base::SplitMix64 rng(31);
  for (const auto& t : kTensors) {
    const double fan = static_cast<double>(t.count) / t.shape[0];
    for (std::size_t k = 0; k < t.count; ++k) params[t.offset + k] = (2 * rng.uniform() - 1) * 1.7 / std::sqrt(fan);
  }
  std::vector<unsigned char> frames(sz(kImageValues * batch));
  for (auto& p : frames) p = static_cast<unsigned char>(rng.next() % 256);
  const unsigned char* ptrs[] = {frames.data(), frames.data() + kImageValues};
  net.load_images(ptrs);
  for (std::size_t k = 0; k < sz(kLatentSize * batch); ++k) net.noise()[k] = 2 * rng.uniform() - 1;

  struct Setting {
    bool sample;
    double kl_weight, kl_tolerance;
  };
  // The third setting floors the KL just above its value, so the floor is active but the
  // total stays small enough for finite differences to resolve.
  net.forward(params.data(), true);
  const double floored = (net.loss(1.0, 0.0).kl + 1.0) / kLatentSize;
  for (const Setting s : {Setting{true, 1.0, 0.0}, Setting{false, 0.5, 0.0}, Setting{true, 1.0, floored}}) {
    INFO("sample " << s.sample << " kl_weight " << s.kl_weight << " kl_tolerance " << s.kl_tolerance);
    auto total = [&] {
      net.forward(params.data(), s.sample);
      return net.loss(s.kl_weight, s.kl_tolerance).total;
    };
    total();
    std::vector<double> grad(kParameterCount);
    net.backward(params.data(), grad.data(), s.sample, s.kl_weight, s.kl_tolerance);
    // Three entries of every tensor: first, last and one in between. The tolerance is looser
    // than the layers' (1e-7): a step of h moves thousands of ReLU inputs, and the few that
    // cross zero bend the difference quotient by up to ~5e-4. A wiring mistake (flatten order,
    // latent, loss scale) shows as an error of order one.
    for (const auto& t : kTensors) {
      for (const std::size_t k : {t.offset, t.offset + t.count / 2 + 1, t.offset + t.count - 1}) {
        INFO(t.layer << (t.is_bias ? ".bias" : ".weight") << " [" << k - t.offset << "]");
        const double h = 1e-5, keep = params[k];
        params[k] = keep + h;
        const double up = total();
        params[k] = keep - h;
        const double down = total();
        params[k] = keep;
        CHECK(grad[k] == Approx((up - down) / (2 * h)).epsilon(1e-3).margin(1e-6));
      }
    }
  }
}
