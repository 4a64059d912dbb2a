// `dosekit dem run`: one DEM discharge case (ground_dem) from a TOML file and/or flags.
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dosekit/cli/command.hpp"
#include "dosekit/cli/dem_flags.hpp"
#include "dosekit/dem/case/run.hpp"

namespace {

using dosekit::cli::add_json_flag;
using dosekit::cli::add_string;
using dosekit::cli::Json;
using dosekit::cli::parse_int;
using dosekit::cli::RunFn;
using dosekit::cli::UsageError;
namespace dem = dosekit::dem;

using RunFlag = dosekit::cli::DemRunFlag;
const std::vector<RunFlag>& run_flags() {
  return dosekit::cli::dem_run_flags();
}

std::string flag_of(const std::string& field) {
  for (const RunFlag& f : run_flags()) {
    if (f.field == field) return std::string("--") + f.flag;
  }
  return field;
}

Json to_json(const dem::CaseResult& r, const dem::CaseConfig& c) {
  Json j = Json::object();
  j["scenario"] = c.scenario;
  j["particles"] = r.particles;
  j["porosity"] = r.porosity;
  j["packing"] = dem::to_string(r.packing);
  j["mass_rate_kg_s"] = r.mass_rate_kg_s;
  j["mass_rate_ci95_kg_s"] = r.mass_rate_ci95_kg_s;
  j["mass_rate_steady"] = r.mass_rate_steady;
  if (r.steady) {
    Json w = Json::object();
    w["t_start_s"] = r.steady->t_start_s;
    w["t_end_s"] = r.steady->t_end_s;
    w["grains"] = r.steady->grains;
    w["mass_rate_kg_s"] = r.steady->mass_rate_kg_s;
    w["mass_rate_ci95_kg_s"] = r.steady->mass_rate_ci95_kg_s;
    w["trend_rel"] = r.steady->trend_rel;
    j["steady"] = w;
    j["steady_reason"] = nullptr;
  } else {
    j["steady"] = nullptr;
    j["steady_reason"] = r.steady_reason;
  }
  j["beverloo_C"] = r.beverloo_C;
  j["head_m"] =
      dosekit::cli::opt_json(r.head_m > 0.0 ? std::optional<double>(r.head_m) : std::nullopt);
  j["reinserted"] = r.reinserted;
  if (c.scenario == "slot") j["mass_rate_per_m_kg_s_m"] = r.mass_rate_kg_s / c.slot_thickness_m;
  j["t_empty_s"] = dosekit::cli::opt_json(r.t_empty_s);
  j["jammed"] = r.jammed;
  j["stop_reason"] = dem::to_string(r.stop_reason);
  j["dt_s"] = r.dt_s;
  j["steps"] = r.steps;
  j["wall_s"] = r.wall_s;
  j["particle_steps_per_s"] = r.particle_steps_per_s;
  j["threads"] = r.threads;
  j["engine"] = r.engine;
  j["ranks"] = r.ranks;
  j["contact_kernel"] = r.contact_kernel;
  j["cohesion_model"] = dem::to_string(c.cohesion_model);
  j["pull_off_n"] = r.pull_off_n;
  j["bond_number"] = dosekit::cli::opt_json(
      std::isfinite(r.bond_number) ? std::optional<double>(r.bond_number) : std::nullopt);
  j["bulk_density_kg_m3"] = r.bulk_density_kg_m3;
  j["fit_t0_s"] = r.fit_t0_s;
  j["fit_t1_s"] = r.fit_t1_s;
  j["fit_points"] = r.fit_points;
  j["mass_initial_kg"] = r.mass_initial_kg;
  j["mass_discharged_kg"] = r.mass_discharged_kg;
  j["settle_time_s"] = r.settle_time_s;
  j["worst_overlap_rel"] = r.worst_overlap_rel;
  j["t_contact_s"] = r.t_contact_s;
  j["neighbor_rebuilds"] = r.neighbor_rebuilds;
  j["seed"] = static_cast<unsigned long long>(c.seed);
  j["stiffness_n_m"] = c.stiffness_n_m;
  j["coarse_graining"] = r.coarse_graining_note;
  j["version"] = DOSEKIT_VERSION_STRING;
  return j;
}

struct DemRunCmd {
  std::optional<std::string> config, scenario, resume;
  std::map<std::string, std::string> values;  // flag -> text, as given
  std::vector<CLI::Option*> options;          // one per run_flags() entry
  std::vector<CLI::Option*> not_with_resume;  // the case's options: the checkpoint holds them
  bool json = false;
};

int run_dem(const DemRunCmd& o) {
  const bool json = o.json;
  const auto& resume = o.resume;
  dem::CaseConfig cfg;
  std::int64_t resume_kill = 0, resume_threads = 0;
  if (resume) {
    for (const CLI::Option* opt : o.not_with_resume) {
      if (opt->count() > 0) {
        throw UsageError(opt->get_name() +
                         " cannot be combined with --resume (the checkpoint "
                         "holds the case)");
      }
    }
    if (const auto it = o.values.find("kill-after-steps"); it != o.values.end()) {
      resume_kill = parse_int(it->second, "--kill-after-steps");
    }
    if (const auto it = o.values.find("threads"); it != o.values.end()) {
      resume_threads = parse_int(it->second, "--threads");
    }
    if (resume_kill < 0) throw UsageError("--kill-after-steps must be >= 0");
    if (resume_threads < 0) throw UsageError("--threads must be >= 1");
    try {
      cfg = dem::checkpoint_config(*resume);
    } catch (const std::runtime_error& e) {
      throw UsageError(std::string("--resume: ") + e.what());
    }
  } else {
    const std::string scenario = o.scenario.value_or("");
    if (o.config) {
      try {
        cfg = dem::load_case_toml(*o.config);
      } catch (const std::runtime_error& e) {
        throw UsageError(std::string("--config: ") + e.what());
      }
      if (!scenario.empty() && scenario != cfg.scenario) {
        throw UsageError("--scenario " + scenario + " contradicts scenario = \"" + cfg.scenario +
                         "\" in " + *o.config);
      }
    } else {
      cfg = dem::default_case(scenario.empty() ? "fig8" : scenario);
    }
    // --head without --particles (and without a case file) fills as many grains as it needs.
    if (o.values.contains("head") && !o.values.contains("particles") && !o.config)
      cfg.particles = 0;
    for (const RunFlag& f : run_flags()) {
      if (const auto it = o.values.find(f.flag); it != o.values.end()) {
        try {
          dem::set_field(cfg, f.field, it->second);
        } catch (const dem::ConfigError& e) {
          throw UsageError(std::string("--") + f.flag + ": " + e.what());
        }
      }
    }
    try {
      dem::validate(cfg);
    } catch (const dem::ConfigError& e) {
      throw UsageError(flag_of(e.field()) + ": " + e.what());
    }
  }
  auto progress = [](double t, double m, std::size_t left) {
    char line[128];
    std::snprintf(line, sizeof line, "dem run: t = %.3f s  discharged %.4g kg  grains left %zu", t,
                  m, left);
    dosekit::cli::progress(line);
  };
  dem::ProgressFn fn;
  if (dosekit::cli::stderr_is_terminal()) fn = progress;
  dem::CaseResult r;
  try {
    r = resume ? dem::resume_case(*resume, fn, resume_kill, resume_threads)
               : dem::run_case(cfg, fn);
  } catch (const dem::ConfigError& e) {
    throw UsageError(flag_of(e.field()) + ": " + e.what());
  }
  dosekit::cli::progress_done();
  const std::string out = resume ? *resume : cfg.out_dir;
  if (!out.empty() && r.stop_reason != dem::StopReason::killed) dem::write_outputs(out, cfg, r);
  dosekit::cli::emit(to_json(r, cfg), json);
  return 0;
}

RunFn setup_dem_run(CLI::App& app) {
  auto o = std::make_shared<DemRunCmd>();
  add_string(app, "--config", o->config, "case file (TOML); the flags below override it");
  add_string(app, "--scenario", o->scenario, "hopper: fig8 (default), slot or silo")
      ->check(CLI::IsMember({"fig8", "slot", "silo"}));
  for (const RunFlag& f : run_flags()) {
    const std::string flag = f.flag;
    o->options.push_back(
        app.add_option_function<std::string>(
               "--" + flag, [o, flag](const std::string& v) { o->values[flag] = v; }, f.help)
            ->type_name(dosekit::cli::dem_value_type(f.field)));
  }
  add_string(app, "--resume", o->resume,
             "continue the checkpointed case in this directory; only --threads and "
             "--kill-after-steps may come with it");
  o->not_with_resume = {app.get_option("--config"), app.get_option("--scenario")};
  for (CLI::Option* opt : o->options) {
    const std::string n = opt->get_name();
    if (n != "--threads" && n != "--kill-after-steps") o->not_with_resume.push_back(opt);
  }
  add_json_flag(app, o->json);
  app.footer(
      "One DEM hopper discharge: fill, settle, open, discharge, steady-rate fit.\n"
      "docs/ground_dem.md");
  return [o] { return run_dem(*o); };
}

}  // namespace

DOSEKIT_COMMAND("dem run",
                "one DEM hopper discharge (fig8 | slot | silo): flow rate, emptying, jam",
                setup_dem_run);
