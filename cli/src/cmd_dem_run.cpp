// `dosekit dem run`: one DEM discharge case (ground_dem) from a TOML file and/or flags.
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "dosekit/cli/command.hpp"
#include "dosekit/dem/case/run.hpp"

namespace {

using dosekit::cli::Args;
using dosekit::cli::Json;
using dosekit::cli::UsageError;
namespace dem = dosekit::dem;

// flag -> CaseConfig field (flags override the TOML file).
const std::vector<std::pair<std::string, std::string>>& flag_fields() {
  static const std::vector<std::pair<std::string, std::string>> m = {
      {"g", "g_m_s2"},           {"g-profile", "g_profile_csv"},
      {"diameter", "diameter_m"}, {"orifice", "orifice_m"},
      {"width", "width_m"},      {"particles", "particles"},
      {"friction", "friction"},  {"wall-friction", "wall_friction"},
      {"restitution", "restitution"}, {"stiffness", "stiffness_n_m"},
      {"contact", "contact"},    {"young", "young_pa"},
      {"cohesion", "cohesion_n"}, {"rolling-friction", "rolling_friction"},
      {"dt", "dt_s"},            {"seed", "seed"},
      {"threads", "threads"},    {"t-max", "t_max_s"},
      {"jam-window", "jam_window_s"}, {"throat-angle", "throat_angle_deg"},
      {"slot-thickness", "slot_thickness_m"}, {"init", "init_bed_csv"},
      {"out", "out_dir"},        {"vtk-every", "vtk_every"},
      {"checkpoint-every", "checkpoint_every"}, {"kill-after-steps", "kill_after_steps"},
      {"density", "density_kg_m3"}, {"settle-t-max", "settle_t_max_s"},
  };
  return m;
}

std::string flag_of(const std::string& field) {
  for (const auto& [flag, f] : flag_fields()) {
    if (f == field) return "--" + flag;
  }
  return field;
}

Json to_json(const dem::CaseResult& r, const dem::CaseConfig& c) {
  Json j = Json::object();
  j.set("scenario", c.scenario);
  j.set("particles", r.particles);
  j.set("porosity", r.porosity);
  j.set("mass_rate_kg_s", r.mass_rate_kg_s);
  j.set("mass_rate_ci95_kg_s", r.mass_rate_ci95_kg_s);
  if (c.scenario == "slot") j.set("mass_rate_per_m_kg_s_m", r.mass_rate_kg_s / c.slot_thickness_m);
  j.set("t_empty_s", r.t_empty_s);
  j.set("jammed", r.jammed);
  j.set("stop_reason", dem::to_string(r.stop_reason));
  j.set("dt_s", r.dt_s);
  j.set("steps", r.steps);
  j.set("wall_s", r.wall_s);
  j.set("particle_steps_per_s", r.particle_steps_per_s);
  j.set("threads", r.threads);
  j.set("contact_kernel", r.contact_kernel);
  j.set("bulk_density_kg_m3", r.bulk_density_kg_m3);
  j.set("fit_t0_s", r.fit_t0_s);
  j.set("fit_t1_s", r.fit_t1_s);
  j.set("fit_points", r.fit_points);
  j.set("mass_initial_kg", r.mass_initial_kg);
  j.set("mass_discharged_kg", r.mass_discharged_kg);
  j.set("settle_time_s", r.settle_time_s);
  j.set("worst_overlap_rel", r.worst_overlap_rel);
  j.set("t_contact_s", r.t_contact_s);
  j.set("neighbor_rebuilds", r.neighbor_rebuilds);
  j.set("seed", static_cast<unsigned long long>(c.seed));
  j.set("stiffness_n_m", c.stiffness_n_m);
  j.set("coarse_graining", r.coarse_graining_note);
  j.set("version", DOSEKIT_VERSION_STRING);
  return j;
}

int run_dem(const std::vector<std::string>& args) {
  Args a(args, {"json"});
  const bool json = a.flag("json");
  const auto resume = a.opt_string("resume");
  dem::CaseConfig cfg;
  std::int64_t resume_kill = 0, resume_threads = 0;
  if (resume) {
    resume_kill = a.get_int("kill-after-steps", 0);
    resume_threads = a.get_int("threads", 0);
    if (resume_kill < 0) throw UsageError("--kill-after-steps must be >= 0");
    if (resume_threads < 0) throw UsageError("--threads must be >= 1");
    a.finish();  // any other flag with --resume is rejected: the checkpoint holds the case
    try {
      cfg = dem::checkpoint_config(*resume);
    } catch (const std::runtime_error& e) {
      throw UsageError(std::string("--resume: ") + e.what());
    }
  } else {
    const auto config = a.opt_string("config");
    const std::string scenario = a.opt_string("scenario").value_or("");
    if (!scenario.empty() && scenario != "fig8" && scenario != "slot" && scenario != "silo") {
      throw UsageError("--scenario: expected one of fig8|slot|silo, got '" + scenario + "'");
    }
    if (config) {
      try {
        cfg = dem::load_case_toml(*config);
      } catch (const std::runtime_error& e) {
        throw UsageError(std::string("--config: ") + e.what());
      }
      if (!scenario.empty() && scenario != cfg.scenario) {
        throw UsageError("--scenario " + scenario + " contradicts scenario = \"" + cfg.scenario + "\" in " + *config);
      }
    } else {
      cfg = dem::default_case(scenario.empty() ? "fig8" : scenario);
    }
    for (const auto& [flag, field] : flag_fields()) {
      if (const auto v = a.opt_string(flag)) {
        try {
          dem::set_field(cfg, field, *v);
        } catch (const dem::ConfigError& e) {
          throw UsageError("--" + flag + ": " + e.what());
        }
      }
    }
    a.finish();
    try {
      dem::validate(cfg);
    } catch (const dem::ConfigError& e) {
      throw UsageError(flag_of(e.field()) + ": " + e.what());
    }
  }
  auto progress = [](double t, double m, std::size_t left) {
    char line[128];
    std::snprintf(line, sizeof line, "dem run: t = %.3f s  discharged %.4g kg  grains left %zu", t, m, left);
    dosekit::cli::progress(line);
  };
  dem::ProgressFn fn;
  if (dosekit::cli::stderr_is_terminal()) fn = progress;
  dem::CaseResult r;
  try {
    r = resume ? dem::resume_case(*resume, fn, resume_kill, resume_threads) : dem::run_case(cfg, fn);
  } catch (const dem::ConfigError& e) {
    throw UsageError(flag_of(e.field()) + ": " + e.what());
  }
  dosekit::cli::progress_done();
  const std::string out = resume ? *resume : cfg.out_dir;
  if (!out.empty() && r.stop_reason != dem::StopReason::killed) dem::write_outputs(out, cfg, r);
  dosekit::cli::emit(to_json(r, cfg), json);
  return 0;
}

}  // namespace

DOSEKIT_COMMAND("dem run", "one DEM hopper discharge (fig8 | slot | silo): flow rate, emptying, jam", run_dem);
