// `dosekit dose --mass M (--g G | --profile-csv P.csv) [--model kirya|beverloo] [--t-start 0]
// [model options] [--json]`: time at which mass M has been delivered, flowing from --t-start
// under constant gravity or a piecewise-linear profile (CSV columns t_s,g_m_s2; held constant
// outside its points). Rate = the model's mass rate at g_ref, scaled by sqrt(g/g_ref).
// Kirya options: --mu --a --d [--kappa --k2] [--length L, default a]; Beverloo options: --D --d
// [--C --k --shape --length]; both: [--density 2900] [--porosity 0.36].
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "dosekit/cli/command.hpp"
#include "dosekit/cli/models_report.hpp"
#include "dosekit/flight/dose_time.hpp"
#include "dosekit/flight/profile_csv.hpp"
#include "dosekit/flight/units.hpp"

namespace dosekit::cli {
namespace {

namespace fl = dosekit::flight;
using dosekit::flight::kG0;
constexpr std::size_t kMaxPoints = 4096;  // profile capacity
using Profile = fl::GravityProfile<double, kMaxPoints>;

// flightlib's one profile reader (profile_csv.hpp) into the flight profile itself.
void read_profile_csv(const std::string& path, Profile& profile) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UsageError("--profile-csv " + path + ": cannot open");
  std::stringstream text;
  text << in.rdbuf();
  const std::string content = text.str();  // the result's views point into it
  double negative_g = 0.0;
  profile.clear();
  const fl::ProfileCsvResult r = fl::read_profile_csv(content, [&](const fl::GravityPoint& p) {
    if (p.g_m_s2 < 0.0) {
      negative_g = p.g_m_s2;
      return fl::Status::invalid_parameter;
    }
    return profile.push_back(p.t_s, p.g_m_s2);
  });
  if (r.fault == fl::ProfileCsvFault::sink_refused && negative_g < 0.0) {
    throw UsageError("--profile-csv " + path + ":" + std::to_string(r.line) +
                     ": g_m_s2 must be >= 0, got " + format_number(negative_g));
  }
  if (r.fault == fl::ProfileCsvFault::sink_refused &&
      r.sink_status == fl::Status::capacity_exceeded) {
    throw UsageError("--profile-csv " + path + ": more than " + std::to_string(kMaxPoints) +
                     " points");
  }
  if (!r.ok()) {
    char message[512];
    (void)fl::format_profile_csv_fault(r, path, message);
    throw UsageError("--profile-csv " + std::string(message));
  }
  if (r.rows == 0) throw UsageError("--profile-csv " + path + ": no data rows");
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

  if (const char* why = fl::dose_time_domain_violation(profile->view(), *rate, o.mass, o.t_start)) {
    model_error(std::string(why) + " (the accepted domain, docs/models.md)",
                fl::Status::out_of_domain);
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
