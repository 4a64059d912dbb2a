// A HIL replay: play a gravity profile through the plant and sensors, exchange CCSDS packets
// with the flight side (the dosekit-flight process over loopback UDP, or the dosekit-flight-m7
// image under qemu-system-arm over an emulated serial line; flight_link.hpp), lockstep or paced
// to the wall clock, inject link faults, and score the flight estimator against the plant's
// truth.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "dosekit/hil/faults.hpp"
#include "dosekit/hil/flight_link.hpp"
#include "dosekit/hil/ground_table.hpp"
#include "dosekit/hil/plant.hpp"
#include "dosekit/hil/profile.hpp"
#include "dosekit/hil/sensors.hpp"

namespace dosekit::hil {

enum class Mode { lockstep, realtime };

/// Pass/fail tolerances of a replay (docs/hil.md states and justifies them).
struct Tolerances {
  double lead_time_s = 5.0;  ///< t_dose_est_s is the estimate made this long before t_dose_true_s
  double dose_time_s = 1.0;  ///< |dose_error_vs_oracle_s| limit (s)
  double dose_mass_rel = 0.03;      ///< |delivered - dose| / dose limit at the end
  double jam_min_duration_s = 1.0;  ///< shorter jams need not be detected
  double jam_latency_s = 2.5;       ///< detection within this time of the jam's start
};

struct ReplayConfig {
  GravityProfile profile = GravityProfile::builtin("fig11");
  GroundTable table = GroundTable::shipped();
  std::string table_path = GroundTable::shipped_path();  ///< handed to the flight side
  PlantConfig plant{};
  SensorConfig sensors{};
  FaultConfig faults{};                ///< applied to both directions (independent streams)
  double sensor_dropout_p = 0.0;       ///< copied into sensors.dropout_p
  double sensor_spike_p = 0.0;         ///< copied into sensors.spike_p
  std::optional<double> dose_mass_kg;  ///< default: what the table delivers by the scenario target
  std::uint64_t seed = 1;
  Mode mode = Mode::lockstep;
  Tolerances tol{};
  double plant_dt_s = 1e-3;    ///< plant integration step (s)
  double close_lead_s = 0.02;  ///< flight controller's close anticipation (s): one tick
  double settle_s = 2.0;       ///< keep running this long after the gate closed at dose
  FlightTarget flight_target = FlightTarget::host;
  std::string flight_exe;                  ///< host: "" = find_flight_executable()
  std::string qemu;                        ///< cortex-m7: "" = find_qemu_system_arm()
  std::string flight_image;                ///< cortex-m7: "" = find_flight_image()
  PilLink pil_link = PilLink::uart;        ///< cortex-m7: UART0, or semihosting FIFOs
  std::string flight_log;                  ///< child stdout/stderr ("" = /dev/null)
  double flight_timeout_s = 2.0;           ///< no answer for this long = dead flight side
  std::optional<double> kill_flight_at_s;  ///< test hook: SIGKILL the flight side at this time
  std::optional<bool> vibrator;            ///< default: the scenario's (fig11: off, others: on)
  // Fail-safe faults (docs/hil.md, "Fail safe"): either one makes the run a fault run, scored
  // on the gate being closed at the end with overdose_kg <= overdose_limit_kg.
  std::optional<double> clock_jump_at_s;        ///< the flight side's clock leaps ahead here
  double clock_jump_by_s = 100.0;               ///< by this much (s)
  std::optional<double> freeze_load_cell_at_s;  ///< the load cell holds its reading from here on
  std::optional<double> dose_timeout_s;  ///< flight controller's dose timeout (default: duration)
  unsigned invalid_close_ticks = 5;      ///< flight controller: invalid steps that close the gate
  unsigned load_frozen_ticks = 12;       ///< flight side: identical readings that mean frozen
};

/// The fail-safe detection span (s): from a frozen load cell to the closed gate, the frozen-
/// reading run (load_frozen_ticks), the estimator's stale time (5 ticks + 1 for its strict >),
/// and invalid_close_ticks, in control ticks at the sensor rate.
double fail_safe_detection_span_s(const ReplayConfig& config);

/// One control tick of the trace.
struct TraceRow {
  double t_s = 0.0;
  double g_m_s2 = 0.0, gx_m_s2 = 0.0, gy_m_s2 = 0.0;
  double accel_meas_m_s2 = 0.0;
  double load_meas_kg = 0.0;
  bool accel_valid = false, load_valid = false;
  double flow_true_kg_s = 0.0;  ///< mean plant flow over the tick
  double mass_true_kg = 0.0;    ///< delivered at the start of the tick
  bool jammed_true = false;
  bool gate_open = false, vibrator_on = false;  ///< actuator state during the tick
  bool have_tm = false;                         ///< telemetry of this tick reached the bench intact
  double flow_est_kg_s = 0.0, flow_sigma_kg_s = 0.0, mass_est_kg = 0.0;
  double ttd_est_s = 0.0, ttd_sigma_s = 0.0;
  bool ttd_valid = false, stale = false;
  int health = 6;  ///< dosekit::flight::link::LinkHealth code
};

struct ReplayResult {
  bool pass = false;
  std::vector<std::string> failures;  ///< why not, one line each
  std::string error;                  ///< a run that could not finish (dead flight side ...)
  double dose_mass_kg = 0.0;
  double delivered_kg = 0.0;
  std::optional<double>
      t_dose_true_s;  ///< true mass reached the dose, or the gate closed at dose first
  std::optional<double> t_dose_est_s;  ///< estimate made at t_dose_true_s - lead_time_s
  std::optional<double>
      t_estimate_made_s;               ///< when that estimate was made (later than the lead point
                                       ///< if no valid estimate existed there: jam, stale data)
  std::optional<double> dose_error_s;  ///< t_dose_est_s - t_dose_true_s
  /// The perfect-knowledge prediction made at the same instant: true delivered mass, true flow
  /// of the table at the true g of that instant, held constant. What the estimator can know.
  std::optional<double> t_dose_oracle_s;
  std::optional<double> dose_error_vs_oracle_s;  ///< t_dose_est_s - t_dose_oracle_s (scored)
  std::optional<double> t_gate_closed_s;
  /// When the gate was last closed, if it had been open and was closed at the end of the run.
  std::optional<double> gate_closed_s;
  /// max(0, delivered - dose) when the gate was closed at the end (null while it is open).
  std::optional<double> overdose_kg;
  double detection_span_s = 0.0;            ///< fail_safe_detection_span_s(config)
  std::optional<double> overdose_limit_kg;  ///< fault runs: the largest plant flow x the span
  int jam_events_true = 0;
  int jam_events_detectable = 0;  ///< lasted >= jam_min_duration_s
  int jam_events_detected = 0;
  std::optional<double> jam_detect_latency_s;  ///< worst over the detected jams
  int jam_false_alarms = 0;
  int jam_alarms_no_gravity =
      0;  ///< "jammed" raised while true g < 0.05 g0 and no flow: not scored
  std::vector<JamEvent> jams;
  std::uint64_t packets_sent = 0;            ///< datagrams the bench put on the wire (all APIDs)
  std::uint64_t packets_received = 0;        ///< datagrams the bench got back
  std::uint64_t packets_rejected = 0;        ///< rejected by the flight side (its last telemetry)
  std::uint64_t packets_rejected_bench = 0;  ///< rejected by the bench (CRC, header, old seq)
  std::uint64_t flight_frames_accepted = 0;
  std::uint64_t flight_stale_steps = 0;
  // The flight estimator's time-fault counters (its last telemetry): samples rejected for a
  // time not finite / not after the last accepted / too far ahead, and time-base re-inits.
  std::uint64_t flight_time_invalid = 0, flight_time_backwards = 0, flight_time_jumps = 0,
                flight_time_rebases = 0;
  FaultCounts faults_up, faults_down;
  std::optional<int> flight_exit_code;
  std::string flight_exit;  ///< "exit code 0", "killed by signal 9 (Killed)"
  int ticks = 0;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  std::vector<TraceRow> trace;
};

/// The default dose: what the table delivers, gate open from the start, no jams, by the
/// scenario's target time (profile.hpp, ScenarioDefaults).
double default_dose_mass_kg(const GravityProfile& profile, const GroundTable& table,
                            const PlantConfig& plant);

/// Runs one replay. Throws LinkError when the bench itself cannot run (no flight executable,
/// sockets); a flight side that dies or stops answering ends the run with result.error set.
ReplayResult run_replay(const ReplayConfig& config,
                        const std::function<void(double)>& progress = {});

}  // namespace dosekit::hil
