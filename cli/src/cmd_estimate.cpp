// `dosekit estimate --samples LOG.csv [--model kirya|beverloo|table --table T.csv] [material and
// geometry options] --target-mass M [--out TRACE.csv] [--json]`: replays a recorded sensor log
// through the flight DoseEstimator (double) and reports its final prediction, the jams it
// flagged and, with --out, every tick's estimate (docs/estimator.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "dosekit/cli/command.hpp"
#include "dosekit/cli/csv.hpp"
#include "dosekit/cli/models_report.hpp"
#include "dosekit/flight/beverloo.hpp"
#include "dosekit/flight/dose_estimator.hpp"
#include "dosekit/flight/flow_prior.hpp"
#include "dosekit/flight/flow_table.hpp"
#include "dosekit/flight/kirya.hpp"
#include "dosekit/flight/units.hpp"

namespace dosekit::cli {
namespace {

namespace fl = dosekit::flight;
using flight::kG0;  // reference gravity of the square-root prior

struct Prior {
  fl::FlowPrior<double> prior;
  Json info = Json::object();
};

// Both laws are exact in sqrt(g): evaluate them once at g0 and let the prior scale with
// sqrt(g / g0). The options and their checks are those of `dosekit kirya` / `dosekit beverloo`.
Prior kirya_prior(const ModelOptions& o) {
  const fl::KiryaParams<double> p = o.kirya(kG0);
  const double length = o.length_m.value_or(p.a_m);  // default: square orifice a x a
  const fl::Material<double> m = o.material();
  const auto r = fl::kirya_orifice_rate(p, length, m);
  if (!r)
    model_error("kirya model rejected --mu --a --d --kappa --k2 --length --density --porosity",
                r.error());
  Prior out;
  out.prior = fl::FlowPrior<double>::sqrt_law(r->mass_rate_kg_s, kG0).value();
  out.info["kind"] = "kirya";
  out.info["rate_ref_kg_s"] = r->mass_rate_kg_s;
  out.info["g_ref_m_s2"] = kG0;
  return out;
}

Prior beverloo_prior(const ModelOptions& o) {
  const fl::BeverlooParams<double> p = o.beverloo(kG0);
  const fl::Material<double> m = o.material();
  const auto r = fl::beverloo_mass_rate(p, m);
  if (!r)
    model_error("beverloo model rejected --D --d --C --k --shape --length --density --porosity",
                r.error());
  Prior out;
  out.prior = fl::FlowPrior<double>::sqrt_law(*r, kG0).value();
  out.info["kind"] = "beverloo";
  out.info["rate_ref_kg_s"] = *r;
  out.info["g_ref_m_s2"] = kG0;
  return out;
}

Prior table_prior(const std::string& path, fl::FlowTable<double>& storage) {
  const CsvTable t = CsvTable::read(path);
  const std::size_t cg = t.require("g_m_s2");
  const std::size_t cr = t.require("mass_rate_kg_s");
  std::vector<std::pair<double, double>> pts;
  for (std::size_t r = 0; r < t.rows(); ++r) pts.emplace_back(t.number(r, cg), t.number(r, cr));
  std::stable_sort(pts.begin(), pts.end(), [](auto& x, auto& y) { return x.first < y.first; });
  std::vector<double> g, rate;
  for (auto& [x, y] : pts) {
    g.push_back(x);
    rate.push_back(y);
  }
  if (const auto s = storage.configure(g, rate); s != fl::Status::ok) {
    throw UsageError("--table " + path + ": not a valid flight table (2.." +
                     std::to_string(fl::kMaxTablePoints) +
                     " points, g > 0 and distinct, rate >= 0): " + fl::to_string(s) +
                     " (dosekit table-header names the line)");
  }
  Prior out;
  out.prior = fl::FlowPrior<double>::table(storage.view()).value();
  out.info["kind"] = "table";
  out.info["table"] = path;
  out.info["points"] = g.size();
  return out;
}

struct LogRow {
  fl::DoseSample<double> s;
};

std::vector<LogRow> read_log(const std::string& path) {
  const CsvTable t = CsvTable::read(path);
  const std::size_t ct = t.require("t_s"), ca = t.require("accel_m_s2"), cm = t.require("mass_kg"),
                    cg = t.require("gate");
  const auto cv = t.find("vibrator");
  const auto cav = t.find("accel_valid");
  const auto cmv = t.find("mass_valid");
  if (t.rows() == 0) throw UsageError(path + ": no samples (header only)");
  std::vector<LogRow> rows;
  rows.reserve(t.rows());
  for (std::size_t r = 0; r < t.rows(); ++r) {
    LogRow row;
    row.s.t_s = t.number(r, ct);
    row.s.accel_m_s2 = t.number(r, ca);
    row.s.mass_kg = t.number(r, cm);
    row.s.gate_open = t.boolean(r, cg);
    row.s.vibrator_on = cv ? t.boolean(r, *cv) : false;
    row.s.accel_valid = cav ? t.boolean(r, *cav) : true;
    row.s.mass_valid = cmv ? t.boolean(r, *cmv) : true;
    if (r > 0 && !(row.s.t_s > rows.back().s.t_s)) {
      throw UsageError(t.where(r) + ": t_s " + t.field(r, ct) +
                       " is not after the previous sample's " + t.field(r - 1, ct) +
                       " (time must increase)");
    }
    rows.push_back(row);
  }
  return rows;
}

// Load-cell noise measured in the log, for a user who does not know it: the robust sigma of the
// second differences of consecutive valid masses, 1.4826 median|d2 m| / sqrt(6) (d2 of white
// noise has variance 6 sigma^2; a smooth flow contributes ~r' dt^2, nothing; spikes and the
// rare flow step do not move a median). Rows with the vibrator off are used when there are at
// least 16 such triples, else the vibrating ones divided by the configured factor. nullopt
// when the log has fewer than 16 triples or shows no noise at all (a quantised, silent cell).
std::optional<double> log_mass_sigma(const std::vector<LogRow>& log, double vib_factor) {
  std::vector<double> quiet, vib;
  for (std::size_t i = 2; i < log.size(); ++i) {
    const auto& a = log[i - 2].s;
    const auto& b = log[i - 1].s;
    const auto& c = log[i].s;
    if (!a.mass_valid || !b.mass_valid || !c.mass_valid) continue;
    if (a.vibrator_on != c.vibrator_on || b.vibrator_on != c.vibrator_on) continue;
    const double d2 = std::fabs(c.mass_kg - 2.0 * b.mass_kg + a.mass_kg);
    if (!std::isfinite(d2)) continue;
    (c.vibrator_on ? vib : quiet).push_back(d2);
  }
  const auto robust_sigma = [](std::vector<double>& v) {
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return 1.4826 * *mid / std::sqrt(6.0);
  };
  constexpr std::size_t kMin = 16;
  double sigma = 0.0;
  if (quiet.size() >= kMin) {
    sigma = robust_sigma(quiet);
  } else if (vib.size() >= kMin) {
    sigma = robust_sigma(vib) / vib_factor;
  } else {
    return std::nullopt;
  }
  if (!(sigma > 0.0)) return std::nullopt;
  return sigma;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

struct EstimateCmd {
  std::string samples;
  std::optional<std::string> table, model, out;
  ModelOptions opts;
  fl::DoseConfig<double> cfg;
  std::optional<double> mass_sigma_kg;
  bool json = false;
};

int run_estimate(EstimateCmd& o) {
  const bool json = o.json;
  const std::string& samples = o.samples;
  const auto& table_path = o.table;
  const std::string model = o.model.value_or(table_path ? "table" : "kirya");
  fl::FlowTable<double> table_storage;
  Prior prior;
  if (model == "table") {
    if (!table_path) throw UsageError("--model table needs --table T.csv");
    o.opts.refuse_other_model("table");
    prior = table_prior(*table_path, table_storage);
  } else if (table_path) {
    throw UsageError("--table is only used with --model table");
  } else if (model == "kirya") {
    o.opts.refuse_other_model(model);
    prior = kirya_prior(o.opts);
  } else {
    o.opts.refuse_other_model(model);
    prior = beverloo_prior(o.opts);
  }
  fl::DoseConfig<double>& cfg = o.cfg;
  cfg.prior = prior.prior;
  const auto& out_path = o.out;

  const std::vector<LogRow> log = read_log(samples);
  // Tick period: the median sample spacing of the log (robust to a few dropouts).
  std::vector<double> dts;
  for (std::size_t i = 1; i < log.size(); ++i) dts.push_back(log[i].s.t_s - log[i - 1].s.t_s);
  if (!dts.empty()) {
    std::nth_element(dts.begin(), dts.begin() + static_cast<std::ptrdiff_t>(dts.size() / 2),
                     dts.end());
    cfg.tick_s = dts[dts.size() / 2];
  }
  std::string sigma_from = "option";
  if (o.mass_sigma_kg) {
    cfg.mass_sigma_kg = *o.mass_sigma_kg;
  } else if (const auto measured = log_mass_sigma(log, cfg.vibration_noise_factor)) {
    cfg.mass_sigma_kg = *measured;
    sigma_from = "log";
  } else {
    sigma_from = "default";
  }
  auto est = std::make_unique<fl::DoseEstimator<double>>();
  if (const auto s = est->configure(cfg); s != fl::Status::ok) {
    throw UsageError(std::string("estimator rejected the configuration: ") + fl::to_string(s));
  }

  std::ofstream trace;
  if (out_path) {
    trace.open(*out_path);
    if (!trace) throw std::runtime_error("--out " + *out_path + ": cannot write");
    trace
        << "t_s,mass_kg,mass_sd_kg,flow_kg_s,flow_sd_kg_s,correction,prior_flow_kg_s,t_done_est_s,"
           "t_done_sd_s,status\n";
  }
  Json jams = Json::array();
  std::size_t stale = 0, implausible = 0;
  for (std::size_t i = 0; i < log.size(); ++i) {
    const fl::Status st = est->update(log[i].s);
    if (st == fl::Status::stale_input) ++stale;
    if (st == fl::Status::implausible_input) ++implausible;
    const auto& e = est->estimate();
    if (e.jam_detected_now) {
      Json j = Json::object();
      j["t_detect_s"] = e.t_s;
      jams.push_back(j);
    }
    if (trace) {
      trace << num(e.t_s) << ',' << num(e.mass_kg) << ',' << num(e.mass_sd_kg) << ','
            << num(e.flow_kg_s) << ',' << num(e.flow_sd_kg_s) << ',' << num(e.correction) << ','
            << num(e.prior_flow_kg_s) << ',' << (e.t_done_valid ? num(e.t_done_s) : "") << ','
            << (e.t_done_valid ? num(e.t_done_sd_s) : "") << ',' << fl::to_string(e.health) << '\n';
    }
    if ((i & 1023U) == 0)
      progress("estimate: tick " + std::to_string(i) + "/" + std::to_string(log.size()));
  }
  progress_done();
  if (trace) {
    trace.close();
    if (!trace) throw std::runtime_error("--out " + *out_path + ": write failed");
  }
  const auto& e = est->estimate();
  Json r = Json::object();
  r["ticks"] = log.size();
  r["t_last_s"] = e.t_s;
  r["target_mass_kg"] = cfg.target_mass_kg;
  r["t_done_est_s"] = e.t_done_valid ? Json(e.t_done_s) : Json();
  r["t_done_sd_s"] = e.t_done_valid ? Json(e.t_done_sd_s) : Json();
  r["dose_complete"] = e.dose_complete;
  r["mass_kg"] = e.mass_kg;
  r["flow_kg_s"] = e.flow_kg_s;
  r["flow_sd_kg_s"] = e.flow_sd_kg_s;
  r["correction"] = e.correction;
  r["health"] = fl::to_string(e.health);
  r["jam_events"] = jams;
  r["stale_samples"] = stale;
  r["implausible_samples"] = implausible;
  r["tick_s"] = cfg.tick_s;
  r["mass_sigma_kg"] = cfg.mass_sigma_kg;
  r["mass_sigma_from"] = sigma_from;
  r["jam_threshold"] = e.jam_threshold;
  r["model"] = prior.info;
  if (out_path) r["trace"] = *out_path;
  emit(r, json);
  return 0;
}

RunFn setup_estimate(CLI::App& app) {
  auto o = std::make_shared<EstimateCmd>();
  fl::DoseConfig<double>& cfg = o->cfg;
  app.add_option("--samples", o->samples, "sensor log CSV: t_s,accel_m_s2,mass_kg,gate[,...]")
      ->required();
  add_string(app, "--model", o->model,
             "flow prior: kirya, beverloo, or table (default: table "
             "with --table, else kirya)")
      ->check(CLI::IsMember({"kirya", "beverloo", "table"}));
  add_string(app, "--table", o->table, "ground table CSV (g_m_s2, mass_rate_kg_s), --model table");
  add_double(app, "--target-mass", cfg.target_mass_kg, "dose to deliver (kg)")
      ->required()
      ->check(check::positive());
  add_double(app, "--mass-sigma", o->mass_sigma_kg,
             "load cell noise, 1 sigma (kg); default: measured in the log")
      ->check(check::positive());
  add_double(app, "--force-sigma", cfg.force_sigma_n,
             "load cell force noise, 1 sigma (N): adds force/|g| to the mass noise")
      ->check(check::non_negative());
  add_double(app, "--jam-false-alarms", cfg.jam_false_alarms_per_h,
             "jam test's design false-alarm rate (per dosing hour)")
      ->check(check::positive());
  add_double(app, "--accel-sigma", cfg.accel_sigma_m_s2, "accelerometer noise, 1 sigma (m/s^2)")
      ->check(check::positive());
  add_double(app, "--jam-window", cfg.jam_window_s,
             "settling time after the gate opens before jams are tested, and resumed hold (s)")
      ->check(check::positive());
  add_double(app, "--stale-after", cfg.stale_after_s, "inputs older than this are stale (s)")
      ->check(check::positive());
  o->opts.add_kirya(app, false);
  o->opts.add_beverloo(app, false);
  o->opts.add_length(app, "Kirya: outlet length (default --a); Beverloo: slot length (m)");
  o->opts.add_material(app);
  add_string(app, "--out", o->out, "CSV of every tick's estimate");
  add_json_flag(app, o->json);
  app.footer(
      "The flight dose estimator over a recorded log (t_s,accel_m_s2,mass_kg,gate).\n"
      "docs/estimator.md");
  return [o] { return run_estimate(*o); };
}

}  // namespace

DOSEKIT_COMMAND("estimate", "replay a sensor log through the flight dose estimator",
                setup_estimate);

}  // namespace dosekit::cli
