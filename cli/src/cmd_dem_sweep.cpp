// `dosekit dem sweep`: runs every (g, seed) case of a DEM sweep into a crash-safe SQLite store,
// skipping finished cases, and writes the reference table (CSV + JSON sidecar) with a Beverloo
// fit. Under `mpirun -np N` the cases are spread over the ranks (rank 0 dispatches and writes).
// `--export-only` runs nothing: it writes the table of what the store holds for the plan.
//
// Test hooks (documented in docs/tables.md, not for users): `--runner fake` replaces the DEM
// engine by a deterministic Beverloo law with seeded noise (`--fake-noise`, `--fake-jam-g`),
// and `--fake-kill-at N` makes the process SIGKILL itself while running its N-th case.
#include <cmath>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dosekit/cli/command.hpp"
#include "dosekit/cli/dem_flags.hpp"
#include "dosekit/cli/figures.hpp"
#include "dosekit/dem/case/liggghts_backend.hpp"
#include "dosekit/dem/case/run.hpp"
#include "dosekit/dem/sweep/campaign.hpp"
#include "dosekit/dem/sweep/config.hpp"
#include "dosekit/dem/sweep/fit.hpp"
#include "dosekit/dem/sweep/run.hpp"
#include "dosekit/dem/sweep/store.hpp"

namespace {

using dosekit::cli::add_double;
using dosekit::cli::add_int;
using dosekit::cli::add_json_flag;
using dosekit::cli::add_string;
using dosekit::cli::Json;
using dosekit::cli::RunFn;
using dosekit::cli::UsageError;
namespace dem = dosekit::dem;

/// CaseConfig fields that a sweep sets itself per case, or that make no sense per case.
const std::set<std::string>& excluded_fields() {
  static const std::set<std::string> s = {"scenario",  "g_m_s2",           "seed",
                                          "threads",   "g_profile_csv",    "out_dir",
                                          "vtk_every", "checkpoint_every", "kill_after_steps"};
  return s;
}

using RunFlag = dosekit::cli::DemRunFlag;

/// `dem run`'s flags (dem_flags.hpp) but for the fields a sweep sets itself.
const std::vector<RunFlag>& flag_fields() {
  static const std::vector<RunFlag> m = [] {
    std::vector<RunFlag> v;
    for (const RunFlag& f : dosekit::cli::dem_run_flags()) {
      if (!excluded_fields().count(f.field)) v.push_back(f);
    }
    return v;
  }();
  return m;
}

/// Every CaseConfig field a sweep file's [run] table may set.
std::set<std::string> run_field_names() {
  std::set<std::string> names;
  const auto fields = nlohmann::json::parse(dem::config_to_json(dem::default_case("fig8")));
  for (const auto& item : fields.items()) {
    if (!excluded_fields().count(item.key())) names.insert(item.key());
  }
  return names;
}

/// The base config of every case: scenario defaults plus the run options, validated.
dem::CaseConfig base_config(const std::string& scenario,
                            const std::map<std::string, std::string>& flags,
                            const std::map<std::string, std::string>& origin) {
  dem::CaseConfig cfg;
  try {
    cfg = dem::default_case(scenario);
  } catch (const std::exception& e) {
    throw UsageError("--scenario: " + std::string(e.what()));
  }
  // A head without a grain count fills as many grains as the head needs (as `dem run`).
  if (flags.contains("head_m") && !flags.contains("particles")) cfg.particles = 0;
  for (const auto& [name, value] : flags) {
    try {
      dem::set_field(cfg, name, value);
    } catch (const std::exception& e) {
      throw UsageError(origin.at(name) + ": " + e.what());
    }
  }
  return cfg;
}

void validate_for_levels(dem::CaseConfig cfg, const std::vector<double>& g_levels,
                         const std::map<std::string, std::string>& origin) {
  for (double g : g_levels) {
    cfg.g_m_s2 = g;
    try {
      dem::validate(cfg);
      dem::check_liggghts_case(cfg);
      if (cfg.engine == "liggghts") dem::check_liggghts_installed(cfg);
    } catch (const dem::ConfigError& e) {
      auto it = origin.find(e.field());
      std::string who = it != origin.end() ? it->second : e.field();
      if (e.field() == "g_m_s2") who = "--g";
      throw UsageError(who + ": " + e.what());
    }
  }
}

dem::CaseRunner make_dem_runner(const dem::CaseConfig& base, std::int64_t threads) {
  return [base, threads](const dem::CaseSpec& spec) {
    dem::CaseConfig cfg = base;
    cfg.g_m_s2 = spec.g_m_s2;
    cfg.seed = spec.seed;
    cfg.threads = threads;
    const dem::CaseResult r = dem::run_case(cfg);
    dem::CaseOutcome o;
    // Only a steady window's rate is a reference; a transient fit (no window) stays in the
    // stored result_json but gives the table no rate.
    const double none = std::numeric_limits<double>::quiet_NaN();
    o.mass_rate_kg_s = r.mass_rate_steady ? r.mass_rate_kg_s : none;
    o.mass_rate_ci95_kg_s = r.mass_rate_steady ? r.mass_rate_ci95_kg_s : none;
    o.t_empty_s = r.t_empty_s;
    o.jammed = r.jammed;
    o.particles = static_cast<std::int64_t>(r.particles);
    o.wall_s = r.wall_s;
    o.inputs_json = dem::config_to_json(cfg);
    o.result_json = dem::result_to_json(r);
    return o;
  };
}

/// Beverloo geometry of a DEM sweep: the scenario's outlet, the mean settled bulk density.
/// Falls back to Table 1's porosity (kTable1Porosity) when no run measured its bed
/// (bulk_density_measured).
dem::BeverlooGeometry dem_geometry(const dem::CaseConfig& base,
                                   const std::vector<dem::FinishedCase>& done, double k,
                                   bool& bulk_density_measured) {
  dem::BeverlooGeometry geo;
  geo.orifice_m = base.orifice_m;
  geo.grain_diameter_m = base.diameter_m;
  geo.k = k;
  if (base.scenario == "slot") {
    geo.form = dem::OrificeForm::slot;
    geo.slot_length_m = base.slot_thickness_m;
  } else {
    geo.form = dem::OrificeForm::square;
  }
  double sum = 0.0;
  std::int64_t n = 0;
  for (const auto& c : done) {
    const auto r = nlohmann::json::parse(c.outcome.result_json, nullptr, false);
    if (r.is_object() && r.contains("bulk_density_kg_m3") && r["bulk_density_kg_m3"].is_number()) {
      const double rho_b = r["bulk_density_kg_m3"].get<double>();
      if (std::isfinite(rho_b) && rho_b > 0.0) {  // a bed too small to measure reports 0
        sum += rho_b;
        ++n;
      }
    }
  }
  bulk_density_measured = n > 0;
  // No run measured its bed: grain density x (1 - Table 1's porosity).
  geo.bulk_density_kg_m3 = n > 0 ? sum / static_cast<double>(n)
                                 : dosekit::cli::dem_bulk_density(base.density_kg_m3, NAN);
  return geo;
}

Json fit_json(const dem::BeverlooFit& f, const dem::BeverlooGeometry& geo) {
  Json fit = Json::object();
  fit["model"] = geo.form == dem::OrificeForm::slot     ? "W = C rho_b g^n L (D - k d)^(3/2)"
                 : geo.form == dem::OrificeForm::square ? "W = (4/pi) C rho_b g^n (D - k d)^(5/2)"
                                                        : "W = C rho_b g^n (D - k d)^(5/2)";
  fit["form"] = geo.form == dem::OrificeForm::slot     ? "slot"
                : geo.form == dem::OrificeForm::square ? "square"
                                                       : "circle";
  fit["k"] = geo.k;
  fit["bulk_density_kg_m3"] = geo.bulk_density_kg_m3;
  fit["orifice_m"] = geo.orifice_m;
  fit["grain_diameter_m"] = geo.grain_diameter_m;
  if (geo.form == dem::OrificeForm::slot) fit["slot_length_m"] = geo.slot_length_m;
  fit["points"] = f.points;
  fit["c_half"] = f.c_half;
  fit["c_half_se"] = f.c_half_se;
  fit["c_free"] = f.c_free;
  fit["c_free_se"] = f.c_free_se;
  fit["g_exponent"] = f.g_exponent;
  fit["g_exponent_se"] = f.g_exponent_se;
  fit["rms_residual_kg_s"] = f.rms_residual_kg_s;
  fit["status"] = f.status;
  return fit;
}

std::string sidecar_path(const std::string& csv) {
  const std::string ext = ".csv";
  if (csv.size() > ext.size() && csv.compare(csv.size() - ext.size(), ext.size(), ext) == 0) {
    return csv.substr(0, csv.size() - ext.size()) + ".json";
  }
  return csv + ".json";
}

void write_text(const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) throw std::runtime_error("cannot write " + path);
  std::fwrite(text.data(), 1, text.size(), f);
  std::fputc('\n', f);
  if (std::fclose(f) != 0) throw std::runtime_error("cannot write " + path);
}

struct SweepCmd {
  std::optional<std::string> config, scenario, g, db, export_csv;
  std::optional<std::int64_t> seeds, seed_base;
  std::optional<double> beverloo_k;
  std::int64_t threads = 1;
  std::map<std::string, std::string> values;  // run flag -> text, as given
  std::string runner = "dem";
  std::vector<CLI::Option*> fake_hooks;
  dem::FakeRunnerParams fake;
  bool export_only = false;
  bool json = false;
};

int run_dem_sweep(SweepCmd& o) {
  const bool as_json = o.json;
  const bool export_only = o.export_only;

  const std::set<std::string> run_names = run_field_names();
  dem::SweepConfig file;
  const std::optional<std::string>& config_path = o.config;
  if (config_path) {
    try {
      file = dem::load_sweep_toml(*config_path, run_names);
    } catch (const dem::SweepConfigError& e) {
      throw UsageError("--config " + std::string(e.what()));
    }
  }
  const std::string scenario = o.scenario.value_or(file.scenario.value_or("fig8"));
  std::vector<double> g_levels;
  if (o.g) {
    g_levels = dosekit::cli::parse_double_list(*o.g, "--g");
  } else if (file.g_levels_m_s2) {
    g_levels = *file.g_levels_m_s2;
  } else {
    throw UsageError("missing required option --g (or g in the sweep file)");
  }
  std::int64_t seeds = 0;
  if (o.seeds) {
    seeds = *o.seeds;
  } else if (file.seeds) {
    seeds = *file.seeds;
  } else {
    throw UsageError("missing required option --seeds (or seeds in the sweep file)");
  }
  if (seeds < 1) throw UsageError("--seeds must be >= 1, got " + std::to_string(seeds));
  const std::int64_t seed_base = o.seed_base.value_or(file.seed_base.value_or(1));
  if (seed_base < 0) throw UsageError("--seed-base must be >= 0");
  if (!o.db && !file.db) throw UsageError("missing required option --db (or db in the sweep file)");
  const std::string db_path = o.db.value_or(file.db.value_or(""));
  const std::optional<std::string> export_csv = o.export_csv ? o.export_csv : file.export_csv;
  const double k = o.beverloo_k.value_or(file.beverloo_k.value_or(1.5));
  if (!(k >= 0.0)) throw UsageError("--beverloo-k must be >= 0");
  const std::int64_t threads = o.threads;

  // Run options: the sweep file's [run] table, overridden by the command line.
  std::map<std::string, std::string> flags = file.run_flags;
  std::map<std::string, std::string> origin;
  for (const auto& [name, line] : file.run_flag_lines) {
    origin[name] = "--config " + *config_path + ":" + std::to_string(line) + ": run." + name;
  }
  for (const RunFlag& f : flag_fields()) {
    if (const auto it = o.values.find(f.flag); it != o.values.end()) {
      flags[f.field] = dem::canonical_value(it->second);
      origin[f.field] = std::string("--") + f.flag;
    }
  }

  const std::string& runner_kind = o.runner;
  for (const CLI::Option* hook : o.fake_hooks) {
    if (hook->count() > 0 && runner_kind != "fake") {
      throw UsageError(hook->get_name() + " is a test hook of --runner fake");
    }
  }
  dem::FakeRunnerParams& fake = o.fake;
  fake.geometry.k = k;

  dem::CaseConfig base;
  dem::CaseRunner runner;
  if (runner_kind == "fake") {
    runner = dem::make_fake_runner(fake);
  } else {
    base = base_config(scenario, flags, origin);
    validate_for_levels(base, g_levels, origin);
    runner = make_dem_runner(base, threads);
  }
  // The ranks and the launcher of a liggghts case do not change its result: not in its key.
  std::map<std::string, std::string> key_flags = flags;
  key_flags.erase("ranks");
  key_flags.erase("mpirun");
  const std::vector<dem::CaseSpec> cases =
      dem::plan_cases(scenario, key_flags, g_levels, seeds, static_cast<std::uint64_t>(seed_base));

  auto progress = [](std::int64_t done, std::int64_t total) {
    dosekit::cli::progress("dem sweep: " + std::to_string(done) + "/" + std::to_string(total) +
                           " cases");
  };
  std::unique_ptr<dem::MpiSession> mpi;
  if (dem::launched_by_mpi()) {
    if (runner_kind != "fake" && base.engine == "liggghts") {
      throw UsageError(
          "--engine liggghts: the sweep starts its own mpirun per case; run it without an MPI "
          "launcher (one sweep per node, or a job array over --seed-base)");
    }
    mpi = std::make_unique<dem::MpiSession>();
  }
  const bool dispatcher = !mpi || mpi->rank() == 0;

  std::unique_ptr<dem::SweepStore> store;
  std::string store_error;
  if (dispatcher) {
    try {
      store = std::make_unique<dem::SweepStore>(db_path);
    } catch (const dem::StoreRefused& e) {
      store_error = e.what();
    }
  }
  if (mpi && mpi->broadcast(store_error.empty() ? 1 : 0) == 0) {
    if (!dispatcher) return 2;  // rank 0 reports it
  }
  if (!store_error.empty()) throw UsageError("--db " + store_error);

  dem::SweepCounts counts;
  if (export_only) {
    if (!dispatcher) return 0;
    counts.total = static_cast<std::int64_t>(cases.size());
    for (const auto& c : cases) counts.skipped += store->contains(c.key()) ? 1 : 0;
  } else if (mpi) {
    counts = dem::run_sweep_mpi(*mpi, cases, store.get(), runner, progress);
    if (!dispatcher) return 0;
  } else {
    counts = dem::run_sweep(cases, *store, runner, progress);
  }
  dosekit::cli::progress_done();

  const std::vector<dem::FinishedCase> done = dem::collect_finished(cases, *store);
  const std::vector<dem::TableRow> rows = dem::aggregate_table(done);
  std::vector<dem::RatePoint> points;
  for (const auto& c : done) {
    if (!c.outcome.jammed) points.push_back({c.spec.g_m_s2, c.outcome.mass_rate_kg_s});
  }
  bool rho_b_measured = true;
  const dem::BeverlooGeometry geo =
      runner_kind == "fake" ? fake.geometry : dem_geometry(base, done, k, rho_b_measured);
  dem::BeverlooFit fit;
  try {
    fit = dem::fit_beverloo(points, geo);
  } catch (const std::invalid_argument& e) {
    fit.status = e.what();  // e.g. D <= k d: the table stands, the correlation does not apply
  }

  Json table = Json::array();
  for (const auto& r : rows) {
    Json row = Json::object();
    row["g_m_s2"] = r.g_m_s2;
    row["mass_rate_kg_s"] = r.mass_rate_kg_s;
    row["mass_rate_ci95_kg_s"] = r.mass_rate_ci95_kg_s;
    row["t_empty_s"] = r.t_empty_s;
    row["jam_fraction"] = r.jam_fraction;
    row["runs"] = r.runs;
    table.push_back(std::move(row));
  }
  Json run_flags = Json::object();
  for (const auto& [name, value] : flags) run_flags[name] = value;
  Json g_json = Json::array();
  for (double g : g_levels) g_json.push_back(g);

  Json out = Json::object();
  out["cases_total"] = counts.total;
  out["cases_run"] = counts.run;
  out["cases_skipped"] = counts.skipped;
  out["cases_missing"] = counts.total - static_cast<std::int64_t>(done.size());
  out["ranks"] = mpi ? mpi->size() : 1;
  out["runner"] = runner_kind;
  out["scenario"] = scenario;
  out["g_levels_m_s2"] = g_json;
  out["seeds"] = seeds;
  out["seed_base"] = seed_base;
  out["run_flags"] = run_flags;
  out["db"] = db_path;
  out["code_version"] = dem::code_version();
  out["table"] = table;
  Json fit_out = fit_json(fit, geo);
  fit_out["bulk_density_source"] = rho_b_measured ? "mean settled bed of the runs"
                                                  : "grain density x (1 - 0.36), Table 1 porosity";
  out["fit"] = fit_out;
  if (export_csv) {
    dem::write_table_csv(*export_csv, rows);
    const std::string sidecar = sidecar_path(*export_csv);
    // The sidecar travels with the table (it is committed with it): paths relative to its own
    // directory, so that it names no machine's directories.
    Json side = out;
    const std::filesystem::path here =
        std::filesystem::absolute(std::filesystem::path(sidecar).parent_path());
    side["db"] = std::filesystem::absolute(db_path).lexically_proximate(here).generic_string();
    side["csv"] = std::filesystem::path(*export_csv).filename().generic_string();
    side["columns"] = dem::kTableCsvHeader;
    write_text(sidecar, dosekit::cli::dump_json(side, 2));
    out["export"] = *export_csv;
    out["sidecar"] = sidecar;
  }
  dosekit::cli::emit(out, as_json);
  return 0;
}

RunFn setup_dem_sweep(CLI::App& app) {
  auto o = std::make_shared<SweepCmd>();
  add_string(app, "--config", o->config, "sweep file (TOML); the command line overrides it");
  add_string(app, "--scenario", o->scenario, "hopper: fig8 (default), slot or silo");
  add_string(app, "--g", o->g, "gravity levels, comma-separated (m/s^2)")
      ->type_name("G1,G2,...")
      ->check(dosekit::cli::check::positive_list());
  add_int(app, "--seeds", o->seeds, "seeds per gravity level");
  add_int(app, "--seed-base", o->seed_base, "first seed (default 1)");
  add_string(app, "--db", o->db, "SQLite store of finished cases (created, resumed)");
  add_string(app, "--export", o->export_csv, "write the reference table CSV (and a .json sidecar)");
  app.add_flag("--export-only", o->export_only, "run nothing: table of what the store holds");
  add_double(app, "--beverloo-k", o->beverloo_k, "k of the Beverloo fit (default 1.5) (-)")
      ->check(dosekit::cli::check::non_negative());
  add_int(app, "--threads", o->threads, "threads per case")
      ->check(dosekit::cli::check::at_least(1));
  for (const RunFlag& f : flag_fields()) {
    const std::string flag = f.flag;
    app.add_option_function<std::string>(
           "--" + flag, [o, flag](const std::string& v) { o->values[flag] = v; }, f.help)
        ->type_name(dosekit::cli::dem_value_type(f.field));
  }
  app.add_option("--runner", o->runner, "test hook: fake replaces the DEM by a Beverloo law")
      ->check(CLI::IsMember({"dem", "fake"}))
      ->capture_default_str();
  o->fake_hooks.push_back(add_double(app, "--fake-noise", o->fake.noise_rel,
                                     "test hook: relative noise of --runner fake (-)")
                              ->check(dosekit::cli::check::non_negative()));
  o->fake_hooks.push_back(add_double(app, "--fake-jam-g", o->fake.jam_g_m_s2,
                                     "test hook: --runner fake jams below this g (m/s^2)"));
  o->fake.kill_at = -1;
  o->fake_hooks.push_back(add_int(app, "--fake-kill-at", o->fake.kill_at,
                                  "test hook: SIGKILL while running the N-th case"));
  add_json_flag(app, o->json);
  app.footer(
      "A resumable gravity sweep into SQLite and its reference table (also under mpirun).\n"
      "docs/tables.md");
  return [o] { return run_dem_sweep(*o); };
}

}  // namespace

DOSEKIT_COMMAND("dem sweep",
                "gravity sweep into a crash-safe store; reference table + Beverloo fit",
                setup_dem_sweep);
