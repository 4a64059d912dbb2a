// Processor in the loop: `dosekit hil replay --flight-target cortex-m7` runs the flight side as
// the dosekit-flight-m7 image under qemu-system-arm, over an emulated serial line. A short
// profile passes with telemetry bit-identical to the host process, byte-stream faults (drop,
// corrupt, duplicate) are survived, killing the emulator ends the run clearly, and a missing
// emulator or image, or an option that makes no sense on a serial line, is exit 2 with a
// message. Skipped where qemu-system-arm or the image (cross-arm-none-eabi preset) is absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "dosekit/hil/flight_link.hpp"
#include "support/run_process.hpp"

using dosekit::test::run_dosekit;
using nlohmann::json;

namespace {

const std::string kProfile = std::string(DOSEKIT_SOURCE_DIR) + "/tests/data/pil/mars-hop-12s.csv";

std::string tmp_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() /
                 ("dosekit_pil_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  return d.string();
}

#define REQUIRE_PIL()                                                                   \
  do {                                                                                  \
    if (dosekit::hil::find_qemu_system_arm().empty())                                   \
      GTEST_SKIP() << "qemu-system-arm not installed (Debian package qemu-system-arm)"; \
    if (dosekit::hil::find_flight_image().empty())                                      \
      GTEST_SKIP() << "no " << dosekit::hil::default_flight_image_path()                \
                   << " (build the cross-arm-none-eabi preset)";                        \
  } while (false)

// The trace's telemetry columns (estimated mass, flow, its sigma, time to dose, its sigma,
// health, received) as text: %.17g, so equal text is equal bits.
std::string telemetry_columns(const std::string& trace_csv) {
  std::ifstream in(trace_csv);
  std::string line, out;
  std::getline(in, line);
  std::vector<std::string> head;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) head.push_back(c);
  const std::vector<std::string> want = {"mass_est_kg", "flow_est_kg_s", "flow_sigma_kg_s",
                                         "ttd_est_s",   "ttd_sigma_s",   "health",
                                         "tm_received", "gate_open"};
  std::vector<std::size_t> idx;
  for (const auto& w : want) {
    const auto it = std::find(head.begin(), head.end(), w);
    EXPECT_NE(it, head.end()) << w;
    idx.push_back(static_cast<std::size_t>(it - head.begin()));
  }
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
    for (const std::size_t i : idx) out += (i < cells.size() ? cells[i] : "?") + ",";
    out += "\n";
  }
  return out;
}

}  // namespace

TEST(Pil, AShortProfilePassesOnTheM7WithTelemetryBitIdenticalToTheHost) {
  REQUIRE_PIL();
  const std::string dir = tmp_dir("identity");
  const auto host =
      run_dosekit("hil replay --profile-csv " + kProfile + " --out " + dir + "/host --json");
  ASSERT_EQ(host.exit_code, 0) << host.out << host.err;
  const auto m7 = run_dosekit("hil replay --profile-csv " + kProfile + " --out " + dir +
                              "/m7 --flight-target cortex-m7 --json");
  ASSERT_EQ(m7.exit_code, 0) << m7.out << m7.err;
  const json j = json::parse(m7.out);
  EXPECT_EQ(j["flight_target"], "cortex-m7");
  EXPECT_EQ(json::parse(host.out)["flight_target"], "host");
  EXPECT_EQ(j["flight_exit_code"], 0);
  EXPECT_EQ(j["ticks"], json::parse(host.out)["ticks"]);
  const std::string a = telemetry_columns(dir + "/host/trace.csv");
  const std::string b = telemetry_columns(dir + "/m7/trace.csv");
  EXPECT_GT(a.size(), 1000u);
  EXPECT_EQ(a, b);
  std::ifstream log(dir + "/m7/flight.log");
  std::stringstream ls;
  ls << log.rdbuf();
  const std::string counts = "dosekit-flight-m7: accepted " +
                             std::to_string(j["flight_frames_accepted"].get<int>()) +
                             " frames, rejected 0 ";
  EXPECT_NE(ls.str().find(counts), std::string::npos) << ls.str();
  std::filesystem::remove_all(dir);
}

TEST(Pil, DroppedCorruptedAndDuplicatedFramesOnTheSerialLineAreSurvived) {
  REQUIRE_PIL();
  const auto r = run_dosekit("hil replay --profile-csv " + kProfile +
                             " --flight-target cortex-m7 --drop 0.05 --corrupt 0.05 "
                             "--duplicate 0.05 --seed 3 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const json j = json::parse(r.out);
  const json& up = j["faults"]["bench_to_flight"];
  EXPECT_GT(up["dropped"].get<int>(), 0);
  EXPECT_GT(up["corrupted"].get<int>(), 0);
  EXPECT_GT(up["duplicated"].get<int>(), 0);
  // Every corrupted or duplicated frame was rejected by the image (framing, CRC or sequence).
  EXPECT_GE(j["packets_rejected"].get<int>(),
            up["corrupted"].get<int>() + up["duplicated"].get<int>() - 2);
  EXPECT_GT(j["flight_stale_steps"].get<int>(), 0);
}

TEST(Pil, KillFlightAtKillsTheEmulator) {
  REQUIRE_PIL();
  const auto r = run_dosekit("hil replay --profile-csv " + kProfile +
                             " --flight-target cortex-m7 --kill-flight-at 4 --json");
  EXPECT_EQ(r.exit_code, 1);
  const json j = json::parse(r.out);
  EXPECT_EQ(j["flight_exit_code"], 137);
  EXPECT_NE(j["error"].get<std::string>().find("killed by signal 9"), std::string::npos);
  EXPECT_LT(j["sim_time_s"].get<double>(), 5.0);
}

TEST(Pil, MissingEmulatorOrImageAndSerialLineMisfitsAreExitTwo) {
  auto bad = [](const std::string& args, const std::string& needle) {
    const auto r = run_dosekit("hil replay --profile-csv " + kProfile + " " + args + " --json");
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_TRUE(r.out.empty()) << args;
    EXPECT_NE(r.err.find(needle), std::string::npos) << args << ": " << r.err;
  };
  bad("--flight-target cortex-m7 --qemu /nonexistent/qemu-system-arm", "qemu-system-arm");
  // A bare name is looked up on PATH, as a shell would.
  bad("--flight-target cortex-m7 --qemu no-such-qemu-here", "no no-such-qemu-here on PATH");
  bad("--flight-target cortex-m7 --qemu sh --flight-image /nonexistent/x.elf", "dosekit-flight-m7");
  bad("--flight-target cortex-m7 --qemu /bin/sh --flight-image /nonexistent/x.elf",
      "dosekit-flight-m7");
  bad("--flight-target cortex-m7 --reorder 0.1", "--reorder");
  bad("--flight-target cortex-m7 --mode realtime", "--mode");
  bad("--flight-target cortex-m7 --flight-exe /bin/true", "--flight-exe");
  bad("--qemu /usr/bin/qemu-system-arm", "--qemu");
  bad("--flight-image x.elf", "--flight-image");
  bad("--flight-target m4", "--flight-target");
  bad("--pil-link semihosting", "--pil-link: only with --flight-target cortex-m7");
  bad("--flight-target cortex-m7 --pil-link spi", "--pil-link");
}

// The semihosting line carries the same COBS bytes as the UART: the same telemetry bits as
// the host process, the same fault pattern survived, and the emulator still dies on request.
TEST(Pil, TheSemihostingLineGivesTheSameTelemetryAsTheUartAndTheHost) {
  REQUIRE_PIL();
  const std::string dir = tmp_dir("semihosting");
  const std::string faults = " --drop 0.05 --corrupt 0.05 --duplicate 0.05 --seed 3";
  const auto host =
      run_dosekit("hil replay --profile-csv " + kProfile + " --out " + dir + "/host --json");
  ASSERT_EQ(host.exit_code, 0) << host.out << host.err;
  const auto semi = run_dosekit("hil replay --profile-csv " + kProfile + " --out " + dir +
                                "/semi --flight-target cortex-m7 --pil-link semihosting --json");
  ASSERT_EQ(semi.exit_code, 0) << semi.out << semi.err;
  const json j = json::parse(semi.out);
  EXPECT_EQ(j["pil_link"], "semihosting");
  EXPECT_EQ(j["flight_exit_code"], 0);
  EXPECT_TRUE(json::parse(host.out)["pil_link"].is_null());
  EXPECT_EQ(telemetry_columns(dir + "/host/trace.csv"), telemetry_columns(dir + "/semi/trace.csv"));

  const auto uart_f =
      run_dosekit("hil replay --profile-csv " + kProfile + " --out " + dir +
                  "/uart_f --flight-target cortex-m7 --pil-link uart --json" + faults);
  const auto semi_f =
      run_dosekit("hil replay --profile-csv " + kProfile + " --out " + dir +
                  "/semi_f --flight-target cortex-m7 --pil-link semihosting --json" + faults);
  ASSERT_EQ(uart_f.exit_code, 0) << uart_f.out << uart_f.err;
  ASSERT_EQ(semi_f.exit_code, 0) << semi_f.out << semi_f.err;
  EXPECT_EQ(json::parse(uart_f.out)["packets_rejected"],
            json::parse(semi_f.out)["packets_rejected"]);
  EXPECT_GT(json::parse(semi_f.out)["packets_rejected"].get<int>(), 0);
  EXPECT_EQ(telemetry_columns(dir + "/uart_f/trace.csv"),
            telemetry_columns(dir + "/semi_f/trace.csv"));

  const auto killed = run_dosekit("hil replay --profile-csv " + kProfile +
                                  " --flight-target cortex-m7 --pil-link semihosting "
                                  "--kill-flight-at 4 --json");
  EXPECT_EQ(killed.exit_code, 1);
  EXPECT_EQ(json::parse(killed.out)["flight_exit_code"], 137);
  std::filesystem::remove_all(dir);
}
