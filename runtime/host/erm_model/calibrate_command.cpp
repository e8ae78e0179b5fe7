// erm-model calibrate: the detection threshold ULe from nominal reconstruction errors
// (METHOD.md section 4): fit a distribution by maximum likelihood, take its rho-quantile.

#include <iomanip>
#include <iostream>
#include <optional>
#include <stdexcept>

#include "algorithms/calibration/mle_fit.hpp"
#include "algorithms/calibration/threshold.hpp"
#include "algorithms/detection/reconstruction_error.hpp"
#include "runtime/host/cli/args.hpp"
#include "runtime/host/cli/json_writer.hpp"
#include "runtime/host/cli/message_text.hpp"
#include "runtime/host/cli/number_file.hpp"
#include "runtime/host/cli/progress_bar.hpp"
#include "runtime/host/erm_model/commands.hpp"
#include "runtime/host/erm_model/parameter_list.hpp"

namespace erm::tools {
namespace {

using calibration::Distribution;

constexpr std::size_t kProgressBarFrom = 100'000;  // values; smaller fits end within a second or two

template <class T>
const T& checked(const calibration::Result<T>& result, const std::string& context) {
  if (!result) throw std::runtime_error(context + result.error());
  return result.value();
}

void print_text(const calibration::Fit& fit, double rho, double ule, const std::string& source) {
  std::cout << "distribution  " << calibration::to_string(fit.distribution);
  if (!source.empty()) std::cout << " (" << fit.n << " errors from " << source << ")";
  std::cout << "\nparameters   ";
  for (const auto name : calibration::parameter_names(fit.distribution)) {
    std::cout << ' ' << name << '=' << std::setprecision(6) << *calibration::get_parameter(fit.params, name);
  }
  if (fit.loglik) std::cout << "\nloglik        " << std::setprecision(8) << *fit.loglik << "   aic " << *fit.aic;
  std::cout << "\nULe           " << std::fixed << std::setprecision(3) << ule << "   (rho = "
            << std::defaultfloat << rho << ")\n";
}

void print_json(const calibration::Fit& fit, double rho, double ule) {
  cli::JsonWriter json(std::cout);
  json.begin_object().field("dist", calibration::to_string(fit.distribution));
  json.key("params").begin_object();
  for (const auto name : calibration::parameter_names(fit.distribution)) {
    json.field(name, *calibration::get_parameter(fit.params, name));
  }
  json.end_object();
  if (fit.loglik) json.field("loglik", *fit.loglik).field("aic", *fit.aic);
  else json.key("loglik").null().key("aic").null();
  json.field("n", static_cast<std::uint64_t>(fit.n)).field("rho", rho).field("ule", ule);
  json.end_object();
}

}  // namespace

int calibrate_command(int argc, const char* const* argv) {
  cli::Args args("erm-model calibrate",
                 "Fits a distribution to nominal reconstruction errors by maximum likelihood and\n"
                 "prints ULe, its rho one-sided limit: P(e < ULe) = rho. With --params, evaluates\n"
                 "the given distribution instead of fitting (and scores it on --errors if given).");
  args.option("errors", "FILE", "nominal errors: one value per line, or CSV with --column")
      .option("column", "NAME", "CSV column holding the errors")
      .option("dist", "NAME", "burr3 | burr12 | lognorm | empirical | auto (lowest AIC)", "auto")
      .option("rho", "R", "one-sided confidence level, in (0, 1)", "0.995")
      .option("params", "LIST", "skip fitting: e.g. c=16.926,d=1.115,loc=-0.103,scale=25.985")
      .flag("json", "print JSON (dist, params, loglik, aic, n, rho, ule)");
  if (!args.parse(argc, argv, 2)) return 0;

  const double rho = args.get_double("rho");
  if (!(rho > 0.0 && rho < 1.0)) throw cli::UsageError("--rho: must be in (0, 1), got " + args.get("rho"));
  const std::string dist_name = args.get("dist");
  const bool automatic = dist_name == "auto";
  const auto dist = calibration::parse_distribution(dist_name);
  if (!automatic && !dist) {
    throw cli::UsageError("--dist: expected burr3, burr12, lognorm, empirical or auto, got " + cli::quote(dist_name));
  }

  std::vector<double> errors;
  const std::string source = args.given("errors") ? args.get("errors") : "";
  // e_t is a sum of squares: a negative value is a broken log, refused by line.
  if (!source.empty()) errors = cli::read_numbers(source, args.given("column") ? args.get("column") : "", 0.0,
                                                  detection::kMaxReconstructionError);  // e_t's domain

  calibration::Fit fit;
  if (args.given("params")) {
    if (automatic || *dist == Distribution::empirical) {
      throw cli::UsageError("--params needs --dist burr3, burr12 or lognorm");
    }
    const auto params = parse_parameter_list(*dist, args.get("params"));
    if (errors.empty()) {
      fit.distribution = *dist;
      fit.params = params;
    } else {
      fit = checked(calibration::evaluate(*dist, params, errors), source + ": ");
    }
  } else {
    if (source.empty()) throw cli::UsageError("give --errors FILE to fit, or --dist and --params to evaluate");
    // Fits of large samples take seconds: a progress bar on stderr (in per mille of the work).
    std::optional<cli::ProgressBar> bar;
    if (errors.size() >= kProgressBarFrom) bar.emplace("calibrate " + dist_name + " n=" + std::to_string(errors.size()), 1000);
    const calibration::FitProgress progress = [&](double done) {
      if (bar) bar->update(static_cast<std::uint64_t>(1000.0 * done));
    };
    fit = checked(automatic ? calibration::fit_auto(errors, progress) : calibration::fit(*dist, errors, progress),
                  source + ": ");
    if (bar) bar->finish();
  }
  const double ule = checked(calibration::quantile(fit, rho), "quantile: ");

  if (args.given("json")) print_json(fit, rho, ule);
  else print_text(fit, rho, ule, source);
  return 0;
}

}  // namespace erm::tools
