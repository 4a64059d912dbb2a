// `dosekit hil replay`: replays a gravity profile through the HIL bench against the flight
// side (--flight-target host: the dosekit-flight process; cortex-m7: the dosekit-flight-m7
// image under qemu-system-arm) and reports pass/fail against the tolerances of docs/hil.md.
// Exit code 0 = pass, 1 = the replay failed its tolerances or could not finish (the JSON
// says why), 2 = bad input.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>

#include "dosekit/cli/command.hpp"
#include "dosekit/cli/hil_report.hpp"
#include "dosekit/flight/link_frames.hpp"
#include "dosekit/hil/replay.hpp"
#include "dosekit/hil/udp.hpp"

namespace dosekit::cli {
namespace {

namespace hil = dosekit::hil;

struct ReplayCmd {
  std::optional<std::string> profile, profile_csv, table, out, flight_exe, qemu, flight_image;
  std::optional<double> dose_mass, kill_flight_at, clock_jump, freeze_load_cell, dose_timeout;
  std::int64_t seed = 1;
  std::string mode = "lockstep";
  std::string plant_flow = "table";
  std::string vibrator;
  std::string flight_target = "host";
  std::optional<std::string> pil_link;
  hil::ReplayConfig cfg;
  bool json = false;
};

int run_hil_replay(ReplayCmd& o) {
  hil::ReplayConfig& cfg = o.cfg;
  if (o.profile.has_value() == o.profile_csv.has_value()) {
    throw UsageError("give exactly one of --profile NAME or --profile-csv FILE");
  }
  try {
    cfg.profile = o.profile ? hil::GravityProfile::builtin(*o.profile)
                            : hil::GravityProfile::from_csv(*o.profile_csv);
  } catch (const hil::ProfileError& e) {
    throw UsageError(std::string(o.profile ? "--profile: " : "--profile-csv: ") + e.what());
  }
  if (o.table) {
    try {
      cfg.table = hil::GroundTable::from_csv(*o.table);
    } catch (const hil::TableError& e) {
      throw UsageError(std::string("--table: ") + e.what());
    }
    cfg.table_path = *o.table;
  }
  if (o.dose_mass) cfg.dose_mass_kg = *o.dose_mass;
  const auto in_profile = [&cfg](const char* name, const std::optional<double>& t) {
    if (t && (*t < cfg.profile.start_s() || *t > cfg.profile.end_s())) {
      throw UsageError(std::string(name) + ": " + std::to_string(*t) +
                       " s is outside the profile (" + std::to_string(cfg.profile.start_s()) +
                       " .. " + std::to_string(cfg.profile.end_s()) + " s)");
    }
  };
  in_profile("--clock-jump", o.clock_jump);
  in_profile("--freeze-load-cell", o.freeze_load_cell);
  cfg.clock_jump_at_s = o.clock_jump;
  cfg.freeze_load_cell_at_s = o.freeze_load_cell;
  if (o.dose_timeout) cfg.dose_timeout_s = *o.dose_timeout;
  cfg.seed = static_cast<std::uint64_t>(o.seed);
  cfg.mode = o.mode == "lockstep" ? hil::Mode::lockstep : hil::Mode::realtime;
  if (o.plant_flow == "beverloo") cfg.plant.flow_law = hil::beverloo_station_rate_kg_s;
  if (o.kill_flight_at) cfg.kill_flight_at_s = *o.kill_flight_at;
  cfg.flight_exe = o.flight_exe.value_or("");
  if (o.flight_target == "host") {
    if (o.qemu) throw UsageError("--qemu: only with --flight-target cortex-m7");
    if (o.flight_image) throw UsageError("--flight-image: only with --flight-target cortex-m7");
    if (o.pil_link) throw UsageError("--pil-link: only with --flight-target cortex-m7");
  } else {
    cfg.flight_target = hil::FlightTarget::cortex_m7;
    if (o.pil_link == "semihosting") cfg.pil_link = hil::PilLink::semihosting;
    if (o.flight_exe) throw UsageError("--flight-exe: only with --flight-target host");
    if (cfg.mode != hil::Mode::lockstep) {
      throw UsageError("--mode: the cortex-m7 flight target runs lockstep only (no timer)");
    }
    if (cfg.faults.reorder_p > 0) {
      throw UsageError("--reorder: a serial line does not reorder (cortex-m7 target)");
    }
    cfg.qemu = o.qemu ? hil::find_on_path(*o.qemu) : hil::find_qemu_system_arm();
    if (o.qemu && cfg.qemu.empty()) {
      throw UsageError("--qemu: no " + *o.qemu + " on PATH (install qemu-system-arm)");
    }
    if (cfg.qemu.empty()) {
      throw UsageError(
          "--flight-target cortex-m7: qemu-system-arm not found (install the Debian package "
          "qemu-system-arm, or give --qemu PATH)");
    }
    if (std::error_code ec; !std::filesystem::exists(cfg.qemu, ec)) {
      throw UsageError("--qemu: " + cfg.qemu + " does not exist (install qemu-system-arm)");
    }
    cfg.flight_image = o.flight_image ? *o.flight_image : hil::find_flight_image();
    if (cfg.flight_image.empty()) {
      throw UsageError("--flight-target cortex-m7: flight image " +
                       hil::default_flight_image_path() +
                       " not found (build it: cmake --preset cross-arm-none-eabi && cmake "
                       "--build --preset cross-arm-none-eabi --target dosekit-flight-m7, or "
                       "give --flight-image PATH)");
    }
    if (std::error_code ec; !std::filesystem::exists(cfg.flight_image, ec)) {
      throw UsageError("--flight-image: " + cfg.flight_image +
                       " does not exist (build target dosekit-flight-m7 in the "
                       "cross-arm-none-eabi preset)");
    }
  }
  if (!o.vibrator.empty()) cfg.vibrator = o.vibrator == "on";
  if (o.out) {
    cfg.flight_log = *o.out + "/flight.log";
    std::error_code ec;
    std::filesystem::create_directories(*o.out, ec);
    if (ec) throw UsageError("--out: cannot create directory " + *o.out + ": " + ec.message());
  }

  const hil::ReplayResult r = run_replay(cfg, [](double f) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "hil replay: %3.0f %%", 100.0 * f);
    progress(buf);
  });
  progress_done();

  Json j = hil_replay_json(cfg, r, o.plant_flow);
  if (o.out) {
    Json files = Json::array();
    Json plot_errors = Json::array();
    write_hil_outputs(*o.out, r, j, files, plot_errors);
    files.push_back(cfg.flight_log);
    j["files"] = files;
    j["plot_errors"] = plot_errors;
  }
  emit(j, o.json);
  if (!r.error.empty()) std::fprintf(stderr, "dosekit hil replay: %s\n", r.error.c_str());
  return r.pass ? 0 : 1;
}

RunFn setup_hil_replay(CLI::App& app) {
  auto o = std::make_shared<ReplayCmd>();
  hil::ReplayConfig& cfg = o->cfg;
  add_string(app, "--profile", o->profile,
             "built-in gravity profile: parabolic-zero, parabolic-moon, parabolic-mars, "
             "mars-surface, moon-surface, fig11");
  add_string(app, "--profile-csv", o->profile_csv, "gravity profile file, columns t_s,g_m_s2");
  app.add_option("--mode", o->mode, "lockstep: as fast as the link allows; realtime: paced")
      ->check(CLI::IsMember({"lockstep", "realtime"}))
      ->capture_default_str();
  add_int(app, "--seed", o->seed, "seed of the plant, sensor and link faults")
      ->check(check::at_least(0));
  add_string(app, "--table", o->table, "ground table CSV (g_m_s2, mass_rate_kg_s) for the plant");
  add_double(app, "--dose-mass", o->dose_mass, "target dose (kg)")->check(check::positive());
  const auto probability = [&app](const char* name, double& p, const char* what) {
    add_double(app, name, p, std::string("probability of ") + what + " (-)")
        ->check(check::in_range(0.0, 1.0));
  };
  probability("--drop", cfg.faults.drop_p, "dropping a packet");
  probability("--duplicate", cfg.faults.duplicate_p, "duplicating a packet");
  probability("--reorder", cfg.faults.reorder_p, "reordering a packet");
  probability("--corrupt", cfg.faults.corrupt_p, "corrupting a packet");
  probability("--sensor-dropout", cfg.sensor_dropout_p, "a sensor sample missing");
  probability("--sensor-spike", cfg.sensor_spike_p, "a sensor sample spiking");
  add_double(app, "--flow-scale", cfg.plant.flow_scale, "factor on the plant's flow rate (-)")
      ->check(check::positive());
  app.add_option("--plant-flow", o->plant_flow, "the plant's flow law")
      ->check(CLI::IsMember({"table", "beverloo"}))
      ->capture_default_str();
  add_double(app, "--hopper-mass", cfg.plant.hopper_mass_kg, "mass in the hopper (kg)")
      ->check(check::positive());
  add_double(app, "--lead-time", cfg.tol.lead_time_s,
             "how long before the dose the estimate is judged (s)")
      ->check(check::positive());
  add_double(app, "--flight-timeout", cfg.flight_timeout_s,
             "longest wait for a dosekit-flight frame (s)")
      ->check(check::positive());
  add_double(app, "--kill-flight-at", o->kill_flight_at,
             "test hook: kill dosekit-flight at this simulated time (s)");
  add_string(app, "--flight-exe", o->flight_exe, "dosekit-flight executable to run");
  app.add_option("--flight-target", o->flight_target,
                 "host: the dosekit-flight process over UDP; cortex-m7: the dosekit-flight-m7 "
                 "image under qemu-system-arm over an emulated serial line")
      ->check(CLI::IsMember({"host", "cortex-m7"}))
      ->capture_default_str();
  app.add_option("--pil-link", o->pil_link,
                 "cortex-m7 line: uart (the board's UART0, a byte per emulator round trip; "
                 "default) or semihosting (the same COBS bytes through host FIFOs, a buffer "
                 "at a time: the fast link)")
      ->check(CLI::IsMember({"uart", "semihosting"}));
  add_string(app, "--qemu", o->qemu, "qemu-system-arm to run (cortex-m7; default: from PATH)");
  add_string(app, "--flight-image", o->flight_image,
             "flight image ELF (cortex-m7; default: the cross-arm-none-eabi build tree's "
             "dosekit-flight-m7.elf)");
  add_double(app, "--clock-jump", o->clock_jump,
             "fault: the flight side's clock leaps ahead at this simulated time (s)");
  add_double(app, "--clock-jump-by", cfg.clock_jump_by_s, "size of that leap (s)")
      ->check(check::positive());
  add_double(app, "--freeze-load-cell", o->freeze_load_cell,
             "fault: the load cell holds its reading from this simulated time on (s)");
  add_double(app, "--dose-timeout", o->dose_timeout,
             "flight controller's dose timeout (s; default: the profile's duration)")
      ->check(check::positive());
  app.add_option("--vibrator", o->vibrator, "vibrator (default: the profile's scenario)")
      ->check(CLI::IsMember({"on", "off"}));
  add_string(app, "--out", o->out, "directory for trace.csv, summary.json, flight.log, PNGs");
  add_json_flag(app, o->json);
  app.footer(
      "Replays a gravity profile through the plant and sensors against dosekit-flight\n"
      "over UDP, or (--flight-target cortex-m7) the flight image on an emulated Cortex-M7\n"
      "over a serial line; exit 0 pass, 1 fail.  docs/hil.md");
  return [o] { return run_hil_replay(*o); };
}

}  // namespace

DOSEKIT_COMMAND("hil replay",
                "replay a gravity profile through the HIL bench against dosekit-flight",
                setup_hil_replay);

}  // namespace dosekit::cli
