// `dosekit demo`: the whole system in a few minutes, what `scripts/run` shows a newcomer.
//   1. flightlib's models (Kirya, Beverloo, DLA) for the sandstone simulant at Earth, Mars, Moon;
//   2. a small DEM reference case (the fig8 hopper) discharged at the three gravities from one
//      settled bed, its flow-rate table against Kirya and Beverloo;
//   3. an HIL replay of `parabolic-mars` against the flight-side estimator (dosekit-flight).
// Everything goes to --out (report.md, CSVs, PNGs); a summary is printed, a line per stage on
// stderr. `--models-only` prints step 1 alone (instant). Exit 1 if the replay fails its
// tolerances.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <thread>

#include "dosekit/cli/command.hpp"
#include "dosekit/cli/figures.hpp"
#include "dosekit/cli/gnuplot.hpp"
#include "dosekit/cli/hil_report.hpp"
#include "dosekit/cli/models_report.hpp"
#include "dosekit/dem/case/run.hpp"
#include "dosekit/hil/replay.hpp"

namespace dosekit::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Grains in the DEM case: half the lower stage of the fig8 hopper (~0.9 g of sandstone), so
// that the three discharges fit the demo's few minutes on 2 cores. Such a bed drains before a
// Beverloo steady state forms (its rate is supply-limited, well below Beverloo's), but the
// gravity scaling from one bed is clean; `--particles` and `dosekit figures` go bigger.
constexpr std::int64_t kDemoParticles = 600;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void stage(const std::string& line) {
  progress_done();
  std::fprintf(stderr, "demo: %s\n", line.c_str());
  std::fflush(stderr);
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

struct DemRow {
  std::string body;
  double g_m_s2;
  dem::CaseResult r;
  double rho_b;            ///< bulk density the models use (kg/m^3)
  bool porosity_measured;  ///< false: bed too thin to measure, Table 1 porosity used
  double kirya_kg_s;       ///< with the DEM bed's bulk density and grain size
  double beverloo_kg_s;    ///< square form, C = 0.58, k = 1.5, same bulk density
};

struct DemPart {
  dem::CaseConfig base;
  std::vector<DemRow> rows;
  std::string table_csv, curve_csv, flow_png, discharge_png;
  double wall_s = 0.0;
};

DemPart run_dem(const std::string& out, std::int64_t particles, int threads,
                const std::vector<std::pair<std::string, double>>& bodies) {
  DemPart d;
  const auto t0 = Clock::now();
  d.base = dem::default_case("fig8");
  d.base.particles = particles;
  d.base.threads = threads;
  d.base.seed = 1;
  d.base.t_max_s = 10.0;
  const std::string bed = out + "/dem/" + bodies.front().first + "/bed.csv";
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const auto& [body, g] = bodies[i];
    dem::CaseConfig c = d.base;
    c.g_m_s2 = g;
    c.out_dir = out + "/dem/" + body;
    // The first case settles the bed (and writes bed.csv); the others discharge that same bed,
    // so the three rates differ by gravity alone.
    if (i > 0) c.init_bed_csv = bed;
    fs::create_directories(c.out_dir);
    char label[96];
    std::snprintf(label, sizeof label, "DEM fig8 %s (g = %.2f m/s^2), case %zu/%zu", body.c_str(),
                  g, i + 1, bodies.size());
    stage(label);
    const auto t_case = Clock::now();
    dem::CaseResult r = dem::run_case(c, [&](double t, double m, std::size_t left) {
      char line[160];
      std::snprintf(line, sizeof line, "  %s: t = %.2f s, out %.2f g, %zu left, %.0f s wall",
                    body.c_str(), t, m * 1e3, left, seconds_since(t_case));
      progress(line);
    });
    dem::write_outputs(c.out_dir, c, r);
    bool measured = false;
    const double rho_b = dem_bulk_density(c.density_kg_m3, r.porosity, &measured);
    d.rows.push_back({
        body,
        g,
        r,
        rho_b,
        measured,
        fig8_kirya_mass_rate(g, c.diameter_m, c.friction, rho_b, c.orifice_m),
        fig8_beverloo_mass_rate(g, c.diameter_m, rho_b, c.orifice_m),
    });
  }
  progress_done();

  d.table_csv = out + "/dem_flow_table.csv";
  std::vector<std::vector<double>> rows;
  for (const auto& x : d.rows) {
    rows.push_back({x.g_m_s2, x.r.mass_rate_kg_s, x.r.mass_rate_ci95_kg_s,
                    x.r.t_empty_s.value_or(NAN), x.porosity_measured ? x.r.porosity : NAN,
                    x.kirya_kg_s, x.beverloo_kg_s, x.r.mass_rate_kg_s / x.kirya_kg_s,
                    x.r.mass_rate_kg_s / x.beverloo_kg_s, x.r.jammed ? 1.0 : 0.0});
  }
  write_csv(d.table_csv,
            "g_m_s2,dem_mass_rate_kg_s,dem_mass_rate_ci95_kg_s,dem_t_empty_s,porosity,"
            "kirya_mass_rate_kg_s,beverloo_mass_rate_kg_s,dem_over_kirya,dem_over_beverloo,jammed",
            rows);
  // The models as curves over g, with the bed density of the Earth case.
  d.curve_csv = out + "/dem_models_curve.csv";
  const double rho_b = d.rows.front().rho_b;
  std::vector<std::vector<double>> curve;
  for (int i = 0; i <= 40; ++i) {
    const double g = 1.0 + 9.5 * i / 40.0;
    curve.push_back(
        {g, fig8_kirya_mass_rate(g, d.base.diameter_m, d.base.friction, rho_b, d.base.orifice_m),
         fig8_beverloo_mass_rate(g, d.base.diameter_m, rho_b, d.base.orifice_m)});
  }
  write_csv(d.curve_csv, "g_m_s2,kirya_mass_rate_kg_s,beverloo_mass_rate_kg_s", curve);
  if (gnuplot_available()) {
    d.flow_png = out + "/dem_flow_vs_g.png";
    render_plot(
        {d.flow_png,
         "Mass flow rate against gravity: DEM (fig8 hopper) and the models",
         "g (m/s^2)",
         "mass flow rate (kg/s)",
         false,
         false,
         "set key top left\nset xrange [0:11]\nset yrange [0:*]",
         {{d.table_csv, 1, 2, "DEM, 95 % interval", "yerrorbars pt 7 ps 1.5 lw 2", 3},
          {d.curve_csv, 1, 2, "Kirya eq 18 x L", "lines lw 2", 0},
          {d.curve_csv, 1, 3, "Beverloo (square, C = 0.58, k = 1.5)", "lines lw 2 dt 2", 0}}});
    d.discharge_png = out + "/dem_discharge.png";
    PlotSpec p{d.discharge_png,
               "DEM discharged mass after the gate opens (same bed)",
               "t after gate opening (s)",
               "discharged mass (kg)",
               false,
               false,
               "set key bottom right",
               {}};
    for (const auto& x : d.rows) {
      p.series.push_back({out + "/dem/" + x.body + "/discharge.csv", 1, 2,
                          x.body + fmt(" (%.2f m/s^2)", x.g_m_s2), "lines lw 2", 0});
    }
    render_plot(p);
  }
  d.wall_s = seconds_since(t0);
  return d;
}

struct HilPart {
  hil::ReplayResult r;
  Json summary;
  Json files = Json::array();
  double wall_s = 0.0;
};

HilPart run_hil(const std::string& out) {
  HilPart h;
  const auto t0 = Clock::now();
  stage("HIL replay of parabolic-mars against dosekit-flight (lockstep)");
  hil::ReplayConfig cfg;
  cfg.profile = hil::GravityProfile::builtin("parabolic-mars");
  const std::string dir = out + "/hil";
  fs::create_directories(dir);
  cfg.flight_log = dir + "/flight.log";
  h.r = hil::run_replay(cfg, [](double f) { progress(fmt("  hil replay: %3.0f %%", 100.0 * f)); });
  progress_done();
  h.summary = hil_replay_json(cfg, h.r, "table");
  Json plot_errors = Json::array();
  write_hil_outputs(dir, h.r, h.summary, h.files, plot_errors);
  h.wall_s = seconds_since(t0);
  return h;
}

std::string opt_s(const std::optional<double>& v, const char* f) {
  return v ? fmt(f, *v) : std::string("-");
}

std::string dem_table_text(const DemPart& d) {
  std::ostringstream o;
  o << "| body | g (m/s^2) | DEM W (g/s) | 95 % | T_empty (s) | porosity | Kirya (g/s) | "
       "Beverloo (g/s) | DEM/Kirya | DEM/Beverloo |\n"
       "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& x : d.rows) {
    o << "| " << x.body << " | " << fmt("%.2f", x.g_m_s2) << " | "
      << fmt("%.2f", x.r.mass_rate_kg_s * 1e3) << " | "
      << fmt("± %.2f", x.r.mass_rate_ci95_kg_s * 1e3) << " | " << opt_s(x.r.t_empty_s, "%.3f")
      << " | " << (x.porosity_measured ? fmt("%.3f", x.r.porosity) : std::string("(0.36)")) << " | "
      << fmt("%.2f", x.kirya_kg_s * 1e3) << " | " << fmt("%.2f", x.beverloo_kg_s * 1e3) << " | "
      << fmt("%.2f", x.r.mass_rate_kg_s / x.kirya_kg_s) << " | "
      << fmt("%.2f", x.r.mass_rate_kg_s / x.beverloo_kg_s) << " |" << (x.r.jammed ? " jammed" : "")
      << "\n";
  }
  return o.str();
}

std::string hil_text(const HilPart& h) {
  const auto& r = h.r;
  std::ostringstream o;
  o << "- result: **" << (r.pass ? "pass" : "FAIL") << "**"
    << (r.error.empty() ? "" : " (" + r.error + ")") << "\n"
    << "- dose " << fmt("%.2f g", r.dose_mass_kg * 1e3) << ", delivered "
    << fmt("%.2f g", r.delivered_kg * 1e3) << "; true dose time "
    << opt_s(r.t_dose_true_s, "%.2f s") << ", estimated " << opt_s(r.t_dose_est_s, "%.2f s")
    << " (error " << opt_s(r.dose_error_s, "%+.2f s") << ", against the perfect-knowledge "
    << "prediction " << opt_s(r.dose_error_vs_oracle_s, "%+.2f s") << ")\n"
    << "- jams: " << r.jam_events_true << " true, " << r.jam_events_detectable << " detectable, "
    << r.jam_events_detected << " detected (worst latency "
    << opt_s(r.jam_detect_latency_s, "%.2f s") << "), " << r.jam_false_alarms << " false alarms\n"
    << "- link: " << r.packets_sent << " packets sent, " << r.packets_received << " received; "
    << r.ticks << " ticks, " << fmt("%.1f s", r.sim_time_s) << " simulated in "
    << fmt("%.2f s", r.wall_time_s) << "\n";
  for (const auto& f : r.failures) o << "- failure: " << f << "\n";
  return o.str();
}

void write_report(const std::string& path, const DemoSettings& s,
                  const std::vector<BodyRow>& models, const DemPart& d, const HilPart& h,
                  std::int64_t particles, int threads, double total_s) {
  std::ofstream f(path);
  f << "# dosekit demo report\n\n"
    << "Made by `dosekit demo` (dosekit " << DOSEKIT_VERSION_STRING << ", DEM code "
    << dem::code_version() << ") in " << fmt("%.0f s", total_s) << " with " << threads
    << " thread(s).\n\n"
    << "## 1. Flow models (flightlib)\n\nSandstone simulant (Table 1): density " << s.density_kg_m3
    << " kg/m^3, porosity " << s.porosity << ", friction mu = " << s.mu
    << ", grains d = " << s.grain_m * 1e3 << " mm, square orifice " << s.orifice_m * 1e3
    << " mm (Kirya: slit a = L = orifice; Beverloo C = " << s.C << ", k = " << s.k
    << "); DLA emptying time of a layer starting xi = " << s.xi_m << " m above a slit of the "
    << "orifice's width at alpha = pi/3 with Kirya's Q.\n\n```\n"
    << models_table_text(s, models) << "```\n\nCSV: `models.csv`.\n\n"
    << "## 2. DEM reference case (ground_dem)\n\nThe fig8 hopper (35 mm box, two converging "
    << "stages, 10 mm square outlet), " << particles << " grains of 1 mm (sd 10 %, "
    << "max/min 1.6), Table 1 friction and density, restitution 0.5; "
    << d.rows.front().r.coarse_graining_note << ". The bed is settled once at Earth gravity "
    << "and the same bed is discharged at each g. W is the steady rate fitted between 20 % "
    << "and 80 % of the discharged mass; the 95 % interval is the fit's (a lower bound: "
    << "replicate seeds with `dosekit dem sweep` for a real error bar). Kirya and Beverloo "
    << "use the bed's own bulk density (porosity in brackets: the bed was too thin to measure, "
    << "Table 1's 0.36 is used).\n\n"
    << dem_table_text(d) << "\n"
    << "![flow rate against g](dem_flow_vs_g.png)\n\n![discharge](dem_discharge.png)\n\n"
    << "Files: `dem_flow_table.csv`, `dem_models_curve.csv`, `dem/<body>/{discharge.csv,"
    << "case.json}`, `dem/" << d.rows.front().body << "/bed.csv`. Run time "
    << fmt("%.0f s", d.wall_s) << ".\n\n"
    << "## 3. HIL replay: parabolic-mars\n\nA parabolic flight's Mars-gravity parabolas "
    << "(hil_sim/profiles) through the plant (ground table flow, jam process) and sensors "
    << "(accelerometer, load cell), against `dosekit-flight` over CCSDS packets on UDP; "
    << "tolerances in docs/hil.md.\n\n"
    << hil_text(h) << "\n"
    << "![mass](hil/mass.png)\n\n![time to dose](hil/time_to_dose.png)\n\n"
    << "Files: `hil/trace.csv`, `hil/summary.json`, `hil/flight.log`. Run time "
    << fmt("%.1f s", h.wall_s) << ".\n";
  if (!f) throw std::runtime_error("cannot write " + path);
}

Json dem_json(const DemPart& d, std::int64_t particles) {
  Json rows = Json::array();
  for (const auto& x : d.rows) {
    Json j = Json::object();
    j["body"] = x.body;
    j["g_m_s2"] = x.g_m_s2;
    j["particles"] = x.r.particles;
    j["porosity"] = x.porosity_measured ? Json(x.r.porosity) : Json();
    j["bulk_density_kg_m3"] = x.rho_b;
    j["porosity_measured"] = x.porosity_measured;
    j["mass_rate_kg_s"] = x.r.mass_rate_kg_s;
    j["mass_rate_ci95_kg_s"] = x.r.mass_rate_ci95_kg_s;
    j["t_empty_s"] = opt_json(x.r.t_empty_s);
    j["jammed"] = x.r.jammed;
    j["stop_reason"] = dem::to_string(x.r.stop_reason);
    j["kirya_mass_rate_kg_s"] = x.kirya_kg_s;
    j["beverloo_mass_rate_kg_s"] = x.beverloo_kg_s;
    j["wall_s"] = x.r.wall_s;
    rows.push_back(j);
  }
  Json j = Json::object();
  j["scenario"] = "fig8";
  j["particles_requested"] = particles;
  j["rows"] = rows;
  j["wall_s"] = d.wall_s;
  return j;
}

struct DemoCmd {
  std::string out = "out";
  std::int64_t particles = kDemoParticles;
  std::int64_t threads =
      std::min<std::int64_t>(std::max(1U, std::thread::hardware_concurrency()), 8);
  bool models_only = false;
  bool json = false;
};

int run_demo(const DemoCmd& o) {
  const bool as_json = o.json;
  const bool models_only = o.models_only;
  const std::string& out = o.out;
  const std::int64_t particles = o.particles;
  const std::int64_t threads = o.threads;
  const DemoSettings s;
  const auto bodies = default_bodies();
  const auto models = models_table(s, bodies);
  if (models_only) {
    if (as_json)
      emit(models_table_json(s, models), true);
    else
      std::fputs(models_table_text(s, models).c_str(), stdout);
    return 0;
  }

  const auto t0 = Clock::now();
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw UsageError("--out: cannot create directory " + out + ": " + ec.message());
  stage("writing to " + out + "/ (report.md, CSVs, PNGs)");
  stage("1/3 flow models (Kirya, Beverloo, DLA) at Earth, Mars, Moon");
  {
    std::vector<std::vector<double>> rows;
    for (const auto& m : models) {
      rows.push_back({m.g_m_s2, m.kirya_Q_m2_s, m.kirya_mass_rate_kg_s, m.beverloo_mass_rate_kg_s,
                      m.dla_T_empty_s});
    }
    write_csv(out + "/models.csv",
              "g_m_s2,kirya_Q_m2_s,kirya_mass_rate_kg_s,beverloo_mass_rate_kg_s,dla_T_empty_s",
              rows);
  }
  stage("2/3 DEM reference case, fig8 hopper, " + std::to_string(particles) + " grains, " +
        std::to_string(threads) + " thread(s)");
  const DemPart d = run_dem(out, particles, static_cast<int>(threads), bodies);
  stage("3/3 HIL replay");
  const HilPart h = run_hil(out);
  const double total_s = seconds_since(t0);
  const std::string report = out + "/report.md";
  write_report(report, s, models, d, h, particles, static_cast<int>(threads), total_s);
  stage("done in " + fmt("%.0f s", total_s) + "; report: " + report);

  if (as_json) {
    Json j = Json::object();
    j["models"] = models_table_json(s, models);
    j["dem"] = dem_json(d, particles);
    j["hil"] = h.summary;
    j["report"] = report;
    j["wall_s"] = total_s;
    emit(j, true);
  } else {
    std::printf("dosekit demo: sandstone simulant, Earth / Mars / Moon\n\n");
    std::fputs(models_table_text(s, models).c_str(), stdout);
    std::printf("\nDEM reference case (fig8 hopper, %lld grains, one bed):\n\n",
                static_cast<long long>(particles));
    std::fputs(dem_table_text(d).c_str(), stdout);
    std::printf("\nHIL replay, parabolic-mars:\n");
    std::fputs(hil_text(h).c_str(), stdout);
    std::printf("\nReport, CSVs and PNGs: %s (%.0f s)\n", report.c_str(), total_s);
  }
  return h.r.pass ? 0 : 1;
}

RunFn setup_demo(CLI::App& app) {
  auto o = std::make_shared<DemoCmd>();
  app.add_option("--out", o->out, "directory for report.md, CSVs and PNGs")->capture_default_str();
  add_int(app, "--particles", o->particles, "grains in the DEM case (a bed to discharge)")
      ->check(check::at_least(100));
  add_int(app, "--threads", o->threads, "DEM threads (default: cores, at most 8)")
      ->check(check::at_least(1));
  app.add_flag("--models-only", o->models_only, "print the models' table alone (instant)");
  add_json_flag(app, o->json);
  app.footer(
      "Models at Earth/Mars/Moon, a small DEM reference case at the three gravities, an HIL\n"
      "replay of parabolic-mars; report.md, CSVs and PNGs in --out.  docs/validation.md");
  return [o] { return run_demo(*o); };
}

}  // namespace
DOSEKIT_COMMAND("demo",
                "The whole system: models, a DEM reference case and an HIL replay, into out/",
                setup_demo);
}  // namespace dosekit::cli
