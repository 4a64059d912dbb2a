// End-to-end replays through `dosekit hil replay` (the bench, dosekit-flight and the link):
// every built-in profile passes in lockstep, Fig. 11's lunar jam clears at 2 g and is detected,
// packet loss and corruption are tolerated, a killed or silent flight side ends the run with a
// clear error, bad input is refused with exit code 2, and with a flight-side clock that leaps
// ahead or a load cell that freezes the run ends with the gate closed and the over-dose within
// what flows in the fail-safe detection span.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "dosekit/hil/profile.hpp"
#include "support/run_process.hpp"

using dosekit::test::run_dosekit;
using nlohmann::json;

namespace {
json replay(const std::string& args, int expect_exit = 0) {
  const auto r = run_dosekit("hil replay " + args + " --json");
  EXPECT_EQ(r.exit_code, expect_exit) << args << "\n" << r.out << "\n" << r.err;
  try {
    return json::parse(r.out);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not JSON: " << r.out;
    return json::object();
  }
}
std::string tmp_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() /
                 ("dosekit_hil_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  return d.string();
}
}  // namespace

TEST(Replay, EveryBuiltinProfilePassesInLockstep) {
  for (const auto& name : dosekit::hil::GravityProfile::builtin_names()) {
    SCOPED_TRACE(name);
    const json j = replay("--profile " + name);
    ASSERT_TRUE(j.contains("pass"));
    EXPECT_TRUE(j["pass"].get<bool>()) << j["failures"].dump();
    for (const char* key :
         {"t_dose_true_s", "t_dose_est_s", "dose_error_s", "jam_events_true", "jam_events_detected",
          "jam_detect_latency_s", "packets_sent", "packets_rejected", "flight_exit_code",
          "gate_closed_s", "overdose_kg", "overdose_limit_kg", "detection_span_s"}) {
      EXPECT_TRUE(j.contains(key)) << key;
    }
    EXPECT_TRUE(j["overdose_limit_kg"].is_null());        // not a fault run
    EXPECT_EQ(j["gate_closed_s"], j["t_gate_closed_s"]);  // closed once, at dose
    EXPECT_LE(j["overdose_kg"].get<double>(), 0.03 * j["dose_mass_kg"].get<double>());
    EXPECT_EQ(j["flight_exit_code"], 0);
    EXPECT_EQ(j["packets_rejected"], 0);  // a clean link rejects nothing
    EXPECT_LE(std::fabs(j["dose_error_vs_oracle_s"].get<double>()),
              j["tolerances"]["dose_time_s"].get<double>());
    EXPECT_LE(std::fabs(j["delivered_kg"].get<double>() - j["dose_mass_kg"].get<double>()),
              0.03 * j["dose_mass_kg"].get<double>());
    EXPECT_GT(j["packets_sent"].get<int>(), 1000);
  }
}

TEST(Replay, Fig11JamsAtLunarGravityClearsAtTwoGAndIsDetected) {
  const json j = replay("--profile fig11");
  ASSERT_GE(j["jams"].size(), 1u);
  const json& jam = j["jams"][0];
  const double g0 = dosekit::hil::kG0;
  EXPECT_NEAR(jam["g_m_s2"].get<double>(), g0 / 6.0, 1e-9);  // formed at lunar g
  EXPECT_LT(jam["t_start_s"].get<double>(), 30.0);
  EXPECT_EQ(jam["cleared_by"], "gravity");
  EXPECT_GE(jam["t_end_s"].get<double>(), 30.0);  // not before the rise to 2 g (30 -> 31 s)
  EXPECT_LE(jam["t_end_s"].get<double>(), 33.0);
  EXPECT_GE(j["jam_events_detected"].get<int>(), 1);
  EXPECT_LE(j["jam_detect_latency_s"].get<double>(), 2.5);
  EXPECT_EQ(j["vibrator"], false);  // the paper's experiment had none
  EXPECT_TRUE(j["pass"].get<bool>());
  // The dose completes in the 2 g phase.
  EXPECT_GT(j["t_dose_true_s"].get<double>(), 31.0);
}

TEST(Replay, TenPercentLossAndOnePercentCorruptionStayWithinTolerance) {
  for (const char* profile : {"parabolic-moon", "mars-surface"}) {
    SCOPED_TRACE(profile);
    const json j = replay(std::string("--profile ") + profile + " --drop 0.1 --corrupt 0.01");
    EXPECT_TRUE(j["pass"].get<bool>()) << j["failures"].dump();
    EXPECT_GT(j["faults"]["bench_to_flight"]["dropped"].get<int>(), 100);
    EXPECT_GT(j["faults"]["bench_to_flight"]["corrupted"].get<int>(), 5);
    // Every corrupted frame that reached the flight side was rejected there.
    EXPECT_GE(j["packets_rejected"].get<int>(),
              j["faults"]["bench_to_flight"]["corrupted"].get<int>() - 1);
    EXPECT_GT(j["flight_stale_steps"].get<int>(), 100);  // the lost frames
  }
}

TEST(Replay, DuplicatesReorderingAndSensorDropoutsAreSurvived) {
  const json j =
      replay("--profile parabolic-mars --duplicate 0.05 --reorder 0.05 --sensor-dropout 0.05");
  EXPECT_TRUE(j["pass"].get<bool>()) << j["failures"].dump();
  EXPECT_GT(j["packets_rejected"].get<int>(), 100);  // duplicates and overtaken frames
}

TEST(Replay, HeavySensorDropoutsAndSpikesRaiseNoFalseJamAlarm) {
  // Issue 23's run: a fifth of the samples lost and 5 % spikes on parabolic-mars gave 5 false
  // jam alarms with the window-slope detector (pairs of same-sign spikes entered its window).
  // Three seeds, each must pass with no false alarm.
  for (const char* seed : {"1", "2", "3"}) {
    SCOPED_TRACE(seed);
    const json j = replay(std::string("--profile parabolic-mars --sensor-dropout 0.2 ") +
                          "--sensor-spike 0.05 --seed " + seed);
    EXPECT_EQ(j["jam_false_alarms"].get<int>(), 0);
    EXPECT_TRUE(j["pass"].get<bool>()) << j["failures"].dump();
  }
}

TEST(Replay, EstimatorLearnsAPlantSlowerOrFasterThanItsTable) {
  // The flight prior is the shipped table; the plant runs 20 % slow, 25 % fast, or on the
  // exact Beverloo law instead of the interpolated table.
  for (const char* extra : {"--flow-scale 0.8", "--flow-scale 1.25", "--plant-flow beverloo"}) {
    SCOPED_TRACE(extra);
    const json j = replay(std::string("--profile parabolic-mars ") + extra);
    EXPECT_TRUE(j["pass"].get<bool>()) << j["failures"].dump();
  }
}

TEST(Replay, AFlightClockLeapingAheadIsSurvivedAndTheDoseEndsAtDose) {
  // The flight side's clock leaps 100 s ahead at t = 20 s: the estimator drops one sample,
  // re-initialises its time base on the next, and the dose ends normally, gate closed.
  const json j = replay("--profile parabolic-mars --clock-jump 20");
  EXPECT_TRUE(j["pass"].get<bool>()) << j["failures"].dump();
  EXPECT_EQ(j["clock_jump_at_s"], 20.0);
  // The estimator's time-fault counters, carried in the telemetry: one sample rejected as a
  // jump, one re-initialisation of the time base, nothing else.
  EXPECT_EQ(j["flight_time_jumps"].get<int>(), 1);
  EXPECT_EQ(j["flight_time_rebases"].get<int>(), 1);
  EXPECT_EQ(j["flight_time_invalid"].get<int>(), 0);
  EXPECT_EQ(j["flight_time_backwards"].get<int>(), 0);
  ASSERT_TRUE(j["gate_closed_s"].is_number());
  EXPECT_NEAR(j["gate_closed_s"].get<double>(), j["t_dose_true_s"].get<double>(), 0.1);
  EXPECT_LE(j["overdose_kg"].get<double>(), j["overdose_limit_kg"].get<double>());
}

TEST(Replay, AFrozenLoadCellClosesTheGateWithinTheDetectionSpan) {
  // Frozen at 20 s (dose far off) and at 64.8 s (0.2 s before the dose is complete, so the
  // gate would over-dose if it stayed open): the gate is closed within the detection span
  // (frozen-reading run + estimator stale time + invalid_close_ticks), for good, and the
  // over-dose stays within the largest flow times that span.
  for (const double t_freeze : {20.0, 64.8}) {
    SCOPED_TRACE(t_freeze);
    const json j =
        replay("--profile parabolic-mars --freeze-load-cell " + std::to_string(t_freeze));
    EXPECT_TRUE(j["pass"].get<bool>()) << j["failures"].dump();
    ASSERT_TRUE(j["gate_closed_s"].is_number());
    const double span = j["detection_span_s"].get<double>();
    EXPECT_GT(span, 0.0);
    EXPECT_GE(j["gate_closed_s"].get<double>(), t_freeze);
    EXPECT_LE(j["gate_closed_s"].get<double>(), t_freeze + span);
    EXPECT_LE(j["overdose_kg"].get<double>(), j["overdose_limit_kg"].get<double>());
    EXPECT_LT(j["delivered_kg"].get<double>(),
              j["dose_mass_kg"].get<double>() + j["overdose_limit_kg"].get<double>());
  }
}

TEST(Replay, ADoseTimeoutClosesTheGateForGood) {
  // Timeout 30 s, the dose needs 65 s: the gate closes at 30 s and stays closed; the replay
  // fails its dose criteria (exit 1) but reports where the gate closed.
  const json j = replay("--profile parabolic-mars --dose-timeout 30", 1);
  ASSERT_TRUE(j["gate_closed_s"].is_number());
  EXPECT_NEAR(j["gate_closed_s"].get<double>(), 30.0, 0.05);
  EXPECT_EQ(j["overdose_kg"], 0.0);
  EXPECT_LT(j["delivered_kg"].get<double>(), 0.7 * j["dose_mass_kg"].get<double>());
}

TEST(Replay, SameSeedGivesTheSameReplay) {
  const json a = replay("--profile moon-surface --seed 5 --drop 0.05");
  const json b = replay("--profile moon-surface --seed 5 --drop 0.05");
  for (const char* key : {"t_dose_true_s", "t_dose_est_s", "jams", "packets_sent",
                          "packets_rejected", "delivered_kg", "jam_detect_latency_s"}) {
    EXPECT_EQ(a[key], b[key]) << key;
  }
}

TEST(Replay, KillingTheFlightSideMidRunFailsClearlyAndFast) {
  const auto r = run_dosekit("hil replay --profile fig11 --kill-flight-at 10 --json");
  EXPECT_EQ(r.exit_code, 1);
  const json j = json::parse(r.out);
  EXPECT_FALSE(j["pass"].get<bool>());
  EXPECT_EQ(j["flight_exit_code"], 137);  // 128 + SIGKILL
  EXPECT_NE(j["error"].get<std::string>().find("killed by signal 9"), std::string::npos);
  EXPECT_NE(r.err.find("replay stopped"), std::string::npos);
  EXPECT_LT(j["sim_time_s"].get<double>(), 11.0);  // stopped at the kill, did not run on
}

TEST(Replay, ASilentFlightSideIsDetectedByTimeout) {
  // A "flight side" that never says hello.
  const std::string dir = tmp_dir("silent");
  std::filesystem::create_directories(dir);
  const std::string exe = dir + "/silent-flight";
  {
    std::ofstream f(exe);
    f << "#!/bin/sh\nexec sleep 30\n";
  }
  std::filesystem::permissions(exe, std::filesystem::perms::owner_all);
  const auto r = run_dosekit("hil replay --profile fig11 --flight-timeout 0.5 --flight-exe " + exe +
                             " --json");
  EXPECT_EQ(r.exit_code, 1);
  const json j = json::parse(r.out);
  EXPECT_NE(j["error"].get<std::string>().find("did not say hello"), std::string::npos);
  EXPECT_EQ(j["flight_exit_code"], 137);  // the bench killed it
  std::filesystem::remove_all(dir);
}

TEST(Replay, OutWritesTheTraceAndPlots) {
  const std::string dir = tmp_dir("out");
  const json j = replay("--profile parabolic-mars --out " + dir);
  std::ifstream csv(dir + "/trace.csv");
  std::string header;
  std::getline(csv, header);
  for (const char* col : {"t_s", "g_m_s2", "mass_true_kg", "mass_est_kg", "flow_true_kg_s",
                          "flow_est_kg_s", "ttd_true_s", "ttd_est_s", "health"}) {
    EXPECT_NE(header.find(col), std::string::npos) << col;
  }
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, j["ticks"].get<int>());
  EXPECT_TRUE(std::filesystem::exists(dir + "/summary.json"));
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) {
    for (const char* png :
         {"gravity.png", "mass.png", "flow.png", "time_to_dose.png", "status.png"}) {
      EXPECT_GT(std::filesystem::file_size(dir + "/" + png), 1000u) << png;
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(Replay, RealtimeModeRunsPacedAndFinishesCleanly) {
  const std::string dir = tmp_dir("rt");
  std::filesystem::create_directories(dir);
  {
    std::ofstream f(dir + "/p.csv");
    f << "t_s,g_m_s2\n0,9.81\n1.5,9.81\n";
  }
  const auto r = run_dosekit("hil replay --profile-csv " + dir +
                             "/p.csv --mode realtime --dose-mass 0.002 --json");
  const json j = json::parse(r.out);
  EXPECT_EQ(j["mode"], "realtime");
  EXPECT_EQ(j["flight_exit_code"], 0);
  EXPECT_GT(j["flight_frames_accepted"].get<int>(), 50);  // of 76 frames
  EXPECT_TRUE(j["error"].is_null());
  std::filesystem::remove_all(dir);
}

TEST(Replay, BadInputIsRefusedWithExitTwoNamingTheOption) {
  auto bad = [](const std::string& args, const std::string& needle) {
    const auto r = run_dosekit("hil replay " + args + " --json");
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_TRUE(r.out.empty()) << args;
    EXPECT_NE(r.err.find(needle), std::string::npos) << args << ": " << r.err;
  };
  bad("", "--profile");
  bad("--profile fig11 --profile-csv x.csv", "exactly one");
  bad("--profile venus", "venus");
  bad("--profile fig11 --drop 1.5", "--drop");
  bad("--profile fig11 --mode fast", "--mode");
  bad("--profile fig11 --dose-mass -1", "--dose-mass");
  bad("--profile fig11 --bogus 1", "--bogus");
  bad("--profile fig11 --plant-flow kirya", "--plant-flow");
  bad("--profile fig11 --flow-scale 0", "--flow-scale");
  bad("--profile fig11 --sensor-spike -0.1", "--sensor-spike");
  bad("--profile fig11 --clock-jump 500", "--clock-jump");
  bad("--profile fig11 --freeze-load-cell -1", "--freeze-load-cell");
  bad("--profile fig11 --dose-timeout 0", "--dose-timeout");
  const std::string dir = tmp_dir("bad");
  std::filesystem::create_directories(dir);
  {
    std::ofstream f(dir + "/p.csv");
    f << "t_s,g_m_s2\n0,1\n2,1\n1,1\n";
  }
  bad("--profile-csv " + dir + "/p.csv", "p.csv:4");
  std::filesystem::remove_all(dir);
}
