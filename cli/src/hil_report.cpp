// The report of a HIL replay (see hil_report.hpp).
#include "dosekit/cli/hil_report.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "dosekit/cli/gnuplot.hpp"

namespace dosekit::cli {
namespace {

namespace hil = dosekit::hil;

Json opt(const std::optional<double>& v) {
  return v ? Json(*v) : Json();
}

Json fault_json(const hil::FaultCounts& c) {
  Json j = Json::object();
  j["packets_in"] = c.packets_in;
  j["dropped"] = c.dropped;
  j["duplicated"] = c.duplicated;
  j["reordered"] = c.reordered;
  j["corrupted"] = c.corrupted;
  return j;
}

}  // namespace

void write_hil_outputs(const std::string& dir, const hil::ReplayResult& r, const Json& summary,
                       Json& files, Json& plot_errors) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create --out directory " + dir + ": " + ec.message());
  const std::string csv = dir + "/trace.csv";
  std::vector<std::vector<double>> rows;
  rows.reserve(r.trace.size());
  for (const auto& t : r.trace) {
    const double ttd_true = r.t_dose_true_s ? std::max(0.0, *r.t_dose_true_s - t.t_s) : NAN;
    rows.push_back({t.t_s,
                    t.g_m_s2,
                    t.gx_m_s2,
                    t.gy_m_s2,
                    t.accel_valid ? t.accel_meas_m_s2 : NAN,
                    t.load_valid ? t.load_meas_kg : NAN,
                    t.mass_true_kg,
                    t.have_tm ? t.mass_est_kg : NAN,
                    t.flow_true_kg_s,
                    t.have_tm ? t.flow_est_kg_s : NAN,
                    t.have_tm ? t.flow_sigma_kg_s : NAN,
                    ttd_true,
                    t.have_tm && t.ttd_valid ? t.ttd_est_s : NAN,
                    t.have_tm && t.ttd_valid ? t.ttd_sigma_s : NAN,
                    static_cast<double>(t.health),
                    t.have_tm ? 1.0 : 0.0,
                    t.stale ? 1.0 : 0.0,
                    t.gate_open ? 1.0 : 0.0,
                    t.vibrator_on ? 1.0 : 0.0,
                    t.jammed_true ? 1.0 : 0.0});
  }
  write_csv(csv,
            "t_s,g_m_s2,gx_m_s2,gy_m_s2,accel_meas_m_s2,load_meas_kg,mass_true_kg,mass_est_kg,"
            "flow_true_kg_s,flow_est_kg_s,flow_sigma_kg_s,ttd_true_s,ttd_est_s,ttd_sigma_s,health,"
            "tm_received,stale,gate_open,vibrator_on,jammed_true",
            rows);
  files.push_back(csv);
  {
    const std::string path = dir + "/summary.json";
    std::ofstream f(path);
    f << dump_json(summary, 2) << "\n";
    if (!f) throw std::runtime_error("cannot write " + path);
    files.push_back(path);
  }
  if (!gnuplot_available()) return;  // the CSV is the record; PNGs are a convenience
  auto plot = [&](const std::string& name, const std::string& title, const std::string& ylabel,
                  std::vector<PlotSeries> series, const std::string& extra = "") {
    PlotSpec s;
    s.png_path = dir + "/" + name;
    s.title = title;
    s.xlabel = "t (s)";
    s.ylabel = ylabel;
    s.extra = extra;
    for (auto& x : series) x.csv_path = csv;
    s.series = std::move(series);
    try {
      render_plot(s);
      files.push_back(s.png_path);
    } catch (const std::runtime_error& e) {
      plot_errors.push_back(e.what());  // e.g. a series with no finite point; the CSV still has it
    }
  };
  plot("gravity.png", "Gravity along the hopper axis", "g (m/s^2)",
       {{"", 1, 5, "accelerometer", "points pt 7 ps 0.2"},
        {"", 1, 2, "profile (true)", "lines lw 2"}});
  plot("mass.png", "Delivered mass", "mass (kg)",
       {{"", 1, 6, "load cell", "points pt 7 ps 0.2"},
        {"", 1, 7, "true", "lines lw 2"},
        {"", 1, 8, "estimated", "lines lw 2 dt 2"}});
  plot("flow.png", "Mass flow", "flow (kg/s)",
       {{"", 1, 9, "true", "lines lw 1"}, {"", 1, 10, "estimated", "lines lw 2"}});
  plot("time_to_dose.png", "Time to dose", "time to dose (s)",
       {{"", 1, 12, "true", "lines lw 2"}, {"", 1, 13, "estimated", "lines lw 2 dt 2"}},
       "set yrange [0:*]");
  plot("status.png",
       "Health (0 nominal, 1 slow, 2 jammed, 3 resumed, 4 stale, 5 implausible), actuators, true "
       "jam",
       "code / state",
       {{"", 1, 15, "health", "steps lw 2"},
        {"", 1, 18, "gate open", "steps lw 1"},
        {"", 1, 19, "vibrator", "steps lw 1"},
        {"", 1, 20, "jammed (true)", "steps lw 1"}},
       "set yrange [-0.2:6.2]");
}

Json hil_replay_json(const hil::ReplayConfig& cfg, const hil::ReplayResult& r,
                     const std::string& plant_flow) {
  Json tol = Json::object();
  tol["lead_time_s"] = cfg.tol.lead_time_s;
  tol["dose_time_s"] = cfg.tol.dose_time_s;
  tol["dose_mass_rel"] = cfg.tol.dose_mass_rel;
  tol["jam_min_duration_s"] = cfg.tol.jam_min_duration_s;
  tol["jam_latency_s"] = cfg.tol.jam_latency_s;
  Json jams = Json::array();
  for (const auto& j : r.jams) {
    Json e = Json::object();
    e["t_start_s"] = j.t_start_s;
    e["t_end_s"] = j.t_end_s >= 0.0 ? Json(j.t_end_s) : Json();
    e["cleared_by"] = j.cleared_by.empty() ? Json() : Json(j.cleared_by);
    e["g_m_s2"] = j.g_start_m_s2;
    jams.push_back(e);
  }
  Json failures = Json::array();
  for (const auto& f : r.failures) failures.push_back(f);
  Json faults = Json::object();
  faults["bench_to_flight"] = fault_json(r.faults_up);
  faults["flight_to_bench"] = fault_json(r.faults_down);

  Json j = Json::object();
  j["pass"] = r.pass;
  j["profile"] = cfg.profile.name();
  j["mode"] = cfg.mode == hil::Mode::lockstep ? "lockstep" : "realtime";
  j["flight_target"] = hil::to_string(cfg.flight_target);
  if (cfg.flight_target == hil::FlightTarget::cortex_m7) {
    j["pil_link"] = hil::to_string(cfg.pil_link);
  } else {
    j["pil_link"] = nullptr;
  }
  j["seed"] = cfg.seed;
  j["table"] = cfg.table_path;
  j["plant_flow"] = plant_flow;
  j["flow_scale"] = cfg.plant.flow_scale;
  j["vibrator"] = cfg.vibrator.value_or(hil::scenario_defaults(cfg.profile).vibrator);
  j["dose_mass_kg"] = r.dose_mass_kg;
  j["delivered_kg"] = r.delivered_kg;
  j["t_dose_true_s"] = opt(r.t_dose_true_s);
  j["t_dose_est_s"] = opt(r.t_dose_est_s);
  j["lead_time_s"] = cfg.tol.lead_time_s;
  j["t_estimate_made_s"] = opt(r.t_estimate_made_s);
  j["dose_error_s"] = opt(r.dose_error_s);
  j["t_dose_oracle_s"] = opt(r.t_dose_oracle_s);
  j["dose_error_vs_oracle_s"] = opt(r.dose_error_vs_oracle_s);
  j["t_gate_closed_s"] = opt(r.t_gate_closed_s);
  j["clock_jump_at_s"] = opt(cfg.clock_jump_at_s);
  j["freeze_load_cell_at_s"] = opt(cfg.freeze_load_cell_at_s);
  j["gate_closed_s"] = opt(r.gate_closed_s);
  j["overdose_kg"] = opt(r.overdose_kg);
  j["overdose_limit_kg"] = opt(r.overdose_limit_kg);
  j["detection_span_s"] = r.detection_span_s;
  j["jam_events_true"] = r.jam_events_true;
  j["jam_events_detectable"] = r.jam_events_detectable;
  j["jam_events_detected"] = r.jam_events_detected;
  j["jam_detect_latency_s"] = opt(r.jam_detect_latency_s);
  j["jam_false_alarms"] = r.jam_false_alarms;
  j["jam_alarms_no_gravity"] = r.jam_alarms_no_gravity;
  j["jams"] = jams;
  j["packets_sent"] = r.packets_sent;
  j["packets_received"] = r.packets_received;
  j["packets_rejected"] = r.packets_rejected;
  j["packets_rejected_bench"] = r.packets_rejected_bench;
  j["flight_frames_accepted"] = r.flight_frames_accepted;
  j["flight_stale_steps"] = r.flight_stale_steps;
  j["flight_time_invalid"] = r.flight_time_invalid;
  j["flight_time_backwards"] = r.flight_time_backwards;
  j["flight_time_jumps"] = r.flight_time_jumps;
  j["flight_time_rebases"] = r.flight_time_rebases;
  j["faults"] = faults;
  j["flight_exit_code"] = r.flight_exit_code ? Json(*r.flight_exit_code) : Json();
  j["flight_exit"] = r.flight_exit;
  j["ticks"] = r.ticks;
  j["sim_time_s"] = r.sim_time_s;
  j["wall_time_s"] = r.wall_time_s;
  j["speedup"] = r.wall_time_s > 0.0 ? Json(r.sim_time_s / r.wall_time_s) : Json();
  j["tolerances"] = tol;
  j["failures"] = failures;
  j["error"] = r.error.empty() ? Json() : Json(r.error);
  return j;
}

}  // namespace dosekit::cli
