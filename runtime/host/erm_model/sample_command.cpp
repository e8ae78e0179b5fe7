// erm-model sample: synthetic reconstruction errors drawn from a distribution by inverse-CDF
// sampling, seeded, for demos and for checking a calibration end to end.

#include <cstdint>
#include <iostream>
#include <optional>
#include <random>

#include "algorithms/calibration/distribution.hpp"
#include "runtime/host/cli/args.hpp"
#include "runtime/host/cli/atomic_output.hpp"
#include "runtime/host/erm_model/commands.hpp"
#include "runtime/host/erm_model/parameter_list.hpp"

namespace erm::tools {

int sample_command(int argc, const char* const* argv) {
  cli::Args args("erm-model sample", "Writes N draws of a distribution, one per line.");
  args.option("dist", "NAME", "burr3 | burr12 | lognorm", "burr3")
      .required("params", "LIST", "e.g. c=16.926,d=1.115,loc=-0.103,scale=25.985")
      .option("n", "N", "number of draws", "1000")
      .option("seed", "S", "seed of the generator", "1")
      .option("out", "FILE", "output file (default: standard output)");
  if (!args.parse(argc, argv, 2)) return 0;

  const auto dist = calibration::parse_distribution(args.get("dist"));
  if (!dist || *dist == calibration::Distribution::empirical) {
    throw cli::UsageError("--dist: expected burr3, burr12 or lognorm, got '" + args.get("dist") + "'");
  }
  const auto params = parse_parameter_list(*dist, args.get("params"));
  const long n = args.get_int("n", 1, 100'000'000);
  std::mt19937_64 rng(static_cast<std::uint64_t>(args.get_int("seed", 0, 0x7FFF'FFFF'FFFF'FFFF)));

  std::optional<cli::AtomicOutput> file;
  if (args.given("out")) file.emplace(args.get("out"));
  std::ostream& out = file ? static_cast<std::ostream&>(*file) : std::cout;
  out.precision(10);
  for (long i = 0; i < n; ++i) {
    // 53 random bits, centred in their interval: strictly inside (0, 1).
    const double uniform = (static_cast<double>(rng() >> 11) + 0.5) * 0x1p-53;
    out << calibration::sample_from_uniform(*dist, params, uniform) << '\n';
  }
  if (file) file->commit();
  else if (!(out << std::flush)) throw std::runtime_error("standard output: write failed");
  return 0;
}

}  // namespace erm::tools
