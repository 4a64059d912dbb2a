// `dosekit dose --mass M (--g G | --profile-csv P.csv) [--model kirya|beverloo] [--t-start 0]
// [model options] [--json]`: time at which mass M has been delivered, flowing from --t-start
// under constant gravity or a piecewise-linear profile (CSV columns t_s,g_m_s2; held constant
// outside its points). Rate = the model's mass rate at g_ref, scaled by sqrt(g/g_ref).
// Kirya options: --mu --a --d [--kappa --k2] [--length L, default a]; Beverloo options: --D --d
// [--C --k --shape --length]; both: [--density 2900] [--porosity 0.36].
#include <cstdio>
#include <memory>

#include "dosekit/cli/command.hpp"
#include "dosekit/cli/csv.hpp"
#include "dosekit/cli/models_report.hpp"
#include "dosekit/flight/dose_time.hpp"
#include "dosekit/flight/units.hpp"

namespace dosekit::cli {
namespace {

namespace fl = dosekit::flight;
using dosekit::flight::kG0;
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
                       Json::number(g));
    if (r > 0 && !(t > profile.view().t_s.back())) {
      throw UsageError("--profile-csv " + csv.where(r) + ": t_s must increase, got " +
                       Json::number(t) + " after " + Json::number(profile.view().t_s.back()));
    }
    if (profile.push_back(t, g) != fl::Status::ok) {
      throw UsageError("--profile-csv " + csv.where(r) + ": invalid point");
    }
  }
}

int run_dose(const std::vector<std::string>& args) {
  Args a(args, {"json"});
  const double mass = a.req_positive("mass");
  const auto g_const = a.opt_double("g");
  const auto csv_path = a.opt_string("profile-csv");
  if (g_const.has_value() == csv_path.has_value()) {
    throw UsageError("give exactly one of --g and --profile-csv");
  }
  if (g_const && !(*g_const > 0.0))
    throw UsageError("--g must be > 0, got " + Json::number(*g_const));
  const double g_ref = g_const ? *g_const : kG0;
  const std::string model = a.get_choice("model", "kirya", {"kirya", "beverloo"});
  const double t_start = a.get_double("t-start", 0.0);

  fl::Result<fl::SqrtGravityRate<double>> rate = fl::fail(fl::Status::not_configured);
  if (model == "kirya") {
    const fl::KiryaParams<double> p = read_kirya(a, g_ref);
    const double length = a.get_positive("length", p.a_m);
    const fl::Material<double> m = read_material(a);
    rate = fl::kirya_rate_model(p, length, m);
  } else {
    const fl::BeverlooParams<double> p = read_beverloo(a, g_ref);
    const fl::Material<double> m = read_material(a);
    rate = fl::beverloo_rate_model(p, m);
  }
  const bool json = a.flag("json");
  a.finish();
  if (!rate) model_error(model + " rejected the model options", rate.error());

  auto profile = std::make_unique<Profile>();  // 64 KiB: not on the stack
  if (csv_path) {
    read_profile_csv(*csv_path, *profile);
  } else if (profile->push_back(0.0, *g_const) != fl::Status::ok) {
    throw UsageError("--g: invalid gravity");
  }

  const auto t = fl::time_to_deliver(profile->view(), *rate, mass, t_start);
  Json out = Json::object();
  out.set("model", model)
      .set("g_ref_m_s2", g_ref)
      .set("mass_rate_ref_kg_s", rate->rate_ref_kg_s)
      .set("mass_kg", mass)
      .set("t_start_s", t_start);
  if (t) {
    out.set("status", "ok").set("t_done_s", *t);
  } else {
    out.set("status", fl::to_string(t.error())).set("t_done_s", nullptr);
    if (t.error() == fl::Status::out_of_domain) {
      out.set("reason", "gravity stays 0 after the profile ends: the mass is never delivered");
    }
  }
  emit(out, json);
  return 0;
}

}  // namespace
DOSEKIT_COMMAND("dose", "Time to deliver a mass under constant gravity or a g(t) profile",
                run_dose);
}  // namespace dosekit::cli
