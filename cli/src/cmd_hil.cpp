// `dosekit hil replay`: replays a gravity profile through the HIL bench against the
// dosekit-flight process and reports pass/fail against the tolerances of docs/hil.md.
// Exit code 0 = pass, 1 = the replay failed its tolerances or could not finish (the JSON
// says why), 2 = bad input.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "dosekit/cli/command.hpp"
#include "dosekit/cli/hil_report.hpp"
#include "dosekit/flight/link_frames.hpp"
#include "dosekit/hil/replay.hpp"
#include "dosekit/hil/udp.hpp"

namespace dosekit::cli {
namespace {

namespace hil = dosekit::hil;

double probability(Args& a, const std::string& name) {
  const double p = a.get_double(name, 0.0);
  if (!(p >= 0.0 && p <= 1.0)) {
    throw UsageError("--" + name + " must be a probability in [0, 1], got " + Json::number(p));
  }
  return p;
}

int run_hil_replay(const std::vector<std::string>& args) {
  Args a(args, {"json"});
  const bool as_json = a.flag("json");
  const auto profile_name = a.opt_string("profile");
  const auto profile_csv = a.opt_string("profile-csv");
  if (profile_name.has_value() == profile_csv.has_value()) {
    throw UsageError("give exactly one of --profile NAME or --profile-csv FILE");
  }
  hil::ReplayConfig cfg;
  try {
    cfg.profile = profile_name ? hil::GravityProfile::builtin(*profile_name)
                               : hil::GravityProfile::from_csv(*profile_csv);
  } catch (const hil::ProfileError& e) {
    throw UsageError(std::string(profile_name ? "--profile: " : "--profile-csv: ") + e.what());
  }
  if (auto table = a.opt_string("table")) {
    try {
      cfg.table = hil::GroundTable::from_csv(*table);
    } catch (const hil::TableError& e) {
      throw UsageError(std::string("--table: ") + e.what());
    }
    cfg.table_path = *table;
  }
  if (a.has("dose-mass")) cfg.dose_mass_kg = a.req_positive("dose-mass");
  const std::int64_t seed = a.get_int("seed", 1);
  if (seed < 0) throw UsageError("--seed must be >= 0");
  cfg.seed = static_cast<std::uint64_t>(seed);
  cfg.mode = a.get_choice("mode", "lockstep", {"lockstep", "realtime"}) == "lockstep" ? hil::Mode::lockstep
                                                                                       : hil::Mode::realtime;
  cfg.faults.drop_p = probability(a, "drop");
  cfg.faults.duplicate_p = probability(a, "duplicate");
  cfg.faults.reorder_p = probability(a, "reorder");
  cfg.faults.corrupt_p = probability(a, "corrupt");
  cfg.sensor_dropout_p = probability(a, "sensor-dropout");
  cfg.sensor_spike_p = probability(a, "sensor-spike");
  cfg.plant.flow_scale = a.get_positive("flow-scale", 1.0);
  const std::string plant_flow = a.get_choice("plant-flow", "table", {"table", "beverloo"});
  if (plant_flow == "beverloo") cfg.plant.flow_law = hil::beverloo_station_rate_kg_s;
  cfg.plant.hopper_mass_kg = a.get_positive("hopper-mass", cfg.plant.hopper_mass_kg);
  cfg.tol.lead_time_s = a.get_positive("lead-time", cfg.tol.lead_time_s);
  cfg.flight_timeout_s = a.get_positive("flight-timeout", cfg.flight_timeout_s);
  if (a.has("kill-flight-at")) cfg.kill_flight_at_s = a.req_double("kill-flight-at");
  cfg.flight_exe = a.get_string("flight-exe", "");
  if (a.has("vibrator")) cfg.vibrator = a.get_choice("vibrator", "on", {"on", "off"}) == "on";
  const auto out = a.opt_string("out");
  if (out) cfg.flight_log = *out + "/flight.log";
  a.finish();
  if (out) {
    std::error_code ec;
    std::filesystem::create_directories(*out, ec);
    if (ec) throw UsageError("--out: cannot create directory " + *out + ": " + ec.message());
  }

  const hil::ReplayResult r = run_replay(cfg, [](double f) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "hil replay: %3.0f %%", 100.0 * f);
    progress(buf);
  });
  progress_done();

  Json j = hil_replay_json(cfg, r, plant_flow);
  if (out) {
    Json files = Json::array();
    Json plot_errors = Json::array();
    write_hil_outputs(*out, r, j, files, plot_errors);
    files.push(cfg.flight_log);
    j.set("files", files).set("plot_errors", plot_errors);
  }
  emit(j, as_json);
  if (!r.error.empty()) std::fprintf(stderr, "dosekit hil replay: %s\n", r.error.c_str());
  return r.pass ? 0 : 1;
}

}  // namespace

DOSEKIT_COMMAND("hil replay", "replay a gravity profile through the HIL bench against dosekit-flight",
                run_hil_replay);

}  // namespace dosekit::cli
