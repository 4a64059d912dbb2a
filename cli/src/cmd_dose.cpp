// `dosekit dose --mass M (--g G | --profile-csv P.csv) [--model kirya|beverloo] [--t-start 0]
// [model options] [--json]`: time at which mass M has been delivered, flowing from --t-start
// under constant gravity or a piecewise-linear profile (CSV columns t_s,g_m_s2; held constant
// outside its points). Rate = the model's mass rate at g_ref, scaled by sqrt(g/g_ref).
// Kirya options: --mu --a --d [--kappa --k2] [--length L, default a]; Beverloo options: --D --d
// [--C --k --shape --length]; both: [--density 2900] [--porosity 0.36].
#include <cstdio>
#include <memory>
#include <optional>

#include "dosekit/cli/command.hpp"
#include "dosekit/cli/csv.hpp"
#include "dosekit/cli/models_report.hpp"
#include "dosekit/flight/dose_time.hpp"

namespace dosekit::cli {
namespace {

namespace fl = dosekit::flight;
constexpr double kG0 = 9.80665;           // g_ref of a profile run (m/s^2)
constexpr std::size_t kMaxPoints = 4096;  // profile capacity
using Profile = fl::GravityProfile<double, kMaxPoints>;

void read_profile_csv(const std::string& path, Profile& profile) {
  const CsvTable csv = CsvTable::read(path);
  const std::size_t ct = csv.require("t_s");
  const std::size_t cg = csv.require("g_m_s2");
  if (csv.rows() == 0) throw UsageError("--profile-csv " + path + ": no data rows");
  if (csv.rows() > kMaxPoints) {
    throw UsageError("--profile-csv " + path + ": more than " + std::to_string(kMaxPoints) +
                     " points");
  }
  for (std::size_t r = 0; r < csv.rows(); ++r) {
    const double t = csv.number(r, ct);
    const double g = csv.number(r, cg);
    if (g < 0.0)
      throw UsageError("--profile-csv " + csv.where(r) + ": g_m_s2 must be >= 0, got " +
                       format_number(g));
    if (r > 0 && !(t > profile.view().t_s.back())) {
      throw UsageError("--profile-csv " + csv.where(r) + ": t_s must increase, got " +
                       format_number(t) + " after " + format_number(profile.view().t_s.back()));
    }
    if (profile.push_back(t, g) != fl::Status::ok) {
      throw UsageError("--profile-csv " + csv.where(r) + ": invalid point");
    }
  }
}

struct DoseCmd {
  double mass = 0.0;
  std::optional<double> g;
  std::optional<std::string> profile_csv;
  std::string model = "kirya";
  double t_start = 0.0;
  ModelOptions opts;
  bool json = false;
};

int run_dose(const DoseCmd& o) {
  if (o.g.has_value() == o.profile_csv.has_value()) {
    throw UsageError("give exactly one of --g and --profile-csv");
  }
  const double g_ref = o.g ? *o.g : kG0;
  o.opts.refuse_other_model(o.model);
  fl::Result<fl::SqrtGravityRate<double>> rate = fl::fail(fl::Status::not_configured);
  if (o.model == "kirya") {
    const fl::KiryaParams<double> p = o.opts.kirya(g_ref);
    rate = fl::kirya_rate_model(p, o.opts.length_m.value_or(p.a_m), o.opts.material());
  } else {
    rate = fl::beverloo_rate_model(o.opts.beverloo(g_ref), o.opts.material());
  }
  if (!rate) model_error(o.model + " rejected the model options", rate.error());

  auto profile = std::make_unique<Profile>();  // 64 KiB: not on the stack
  if (o.profile_csv) {
    read_profile_csv(*o.profile_csv, *profile);
  } else if (profile->push_back(0.0, *o.g) != fl::Status::ok) {
    throw UsageError("--g: invalid gravity");
  }

  const auto t = fl::time_to_deliver(profile->view(), *rate, o.mass, o.t_start);
  Json out = Json::object();
  out["model"] = o.model;
  out["g_ref_m_s2"] = g_ref;
  out["mass_rate_ref_kg_s"] = rate->rate_ref_kg_s;
  out["mass_kg"] = o.mass;
  out["t_start_s"] = o.t_start;
  if (t) {
    out["status"] = "ok";
    out["t_done_s"] = *t;
  } else {
    out["status"] = fl::to_string(t.error());
    out["t_done_s"] = nullptr;
    if (t.error() == fl::Status::out_of_domain) {
      out["reason"] = "gravity stays 0 after the profile ends: the mass is never delivered";
    }
  }
  emit(out, o.json);
  return 0;
}

RunFn setup_dose(CLI::App& app) {
  auto o = std::make_shared<DoseCmd>();
  add_double(app, "--mass", o->mass, "mass to deliver (kg)")->required()->check(check::positive());
  add_double(app, "--g", o->g, "constant gravity, or give --profile-csv (m/s^2)")
      ->check(check::positive());
  add_string(app, "--profile-csv", o->profile_csv,
             "piecewise-linear g(t), CSV columns t_s,g_m_s2 (s, m/s^2)");
  app.add_option("--model", o->model, "flow law")
      ->check(CLI::IsMember({"kirya", "beverloo"}))
      ->capture_default_str();
  add_double(app, "--t-start", o->t_start, "time the flow starts (s)");
  o->opts.add_kirya(app, false);
  o->opts.add_beverloo(app, false);
  o->opts.add_length(app,
                     "Kirya: outlet length (default --a); Beverloo: slot length, slot only (m)");
  o->opts.add_material(app);
  add_json_flag(app, o->json);
  app.footer(
      "Time at which M kg are delivered under constant g or a piecewise-linear g(t)\n"
      "(CSV t_s,g_m_s2). Kirya needs --mu --a --d, Beverloo --D --d.  docs/models.md");
  return [o] { return run_dose(*o); };
}

}  // namespace
DOSEKIT_COMMAND("dose", "Time to deliver a mass under constant gravity or a g(t) profile",
                setup_dose);
}  // namespace dosekit::cli
