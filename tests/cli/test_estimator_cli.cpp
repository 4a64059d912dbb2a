// End-to-end checks of `dosekit estimate`, `dosekit packet` and `dosekit table-header`: the JSON
// contract, golden packets, the generated flight header being up to date, and exit code 2 with
// a line number / option name for every bad input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>

#include "dosekit/cli/csv.hpp"
#include "dosekit/cli/options.hpp"
#include "support/run_process.hpp"

namespace {

using dosekit::test::read_file;
using dosekit::test::run_dosekit;
using nlohmann::json;
namespace fs = std::filesystem;

const std::string kSrc = DOSEKIT_SOURCE_DIR;
const std::string kLog = kSrc + "/tests/data/estimator/example_log.csv";
const std::string kTable = kSrc + "/tests/data/estimator/example_table.csv";

// Truth of the example log (tests/data/estimator/make_examples.py): flow 0.85 * 0.039 *
// sqrt(3.71 / 9.80665) while open and not blocked; gate opens at 0.5 s, blocked 3.0..4.0 s.
const double kFlow = 0.85 * 0.039 * std::sqrt(3.71 / 9.80665);

std::string temp_path(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("dosekit_estimator_cli_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return (d / name).string();
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string p = temp_path(name);
  std::ofstream(p) << text;
  return p;
}

// A bad input: exit 2, nothing on stdout, one line on stderr that contains `needle`.
void expect_usage_error(const std::string& args, const std::string& needle) {
  const auto r = run_dosekit(args);
  EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
  EXPECT_TRUE(r.out.empty()) << args << "\n" << r.out;
  EXPECT_NE(r.err.find(needle), std::string::npos) << args << "\nstderr: " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST(EstimateCli, ExampleLogPredictsTheDoseTimeAndFlagsTheOneJam) {
  const std::string trace = temp_path("trace.csv");
  const auto r = run_dosekit("estimate --samples " + kLog + " --model table --table " + kTable +
                             " --target-mass 0.2 --out " + trace + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["ticks"], 801);
  // Prediction made at the last tick (8 s): 0.5 s closed + 1 s blocked + 0.2 kg / flow.
  const double t_done_true = 0.5 + 1.0 + 0.2 / kFlow;
  const double remaining = t_done_true - 8.0;
  EXPECT_NEAR(j["t_done_est_s"].get<double>(), t_done_true, 0.05 * remaining);
  EXPECT_GT(j["t_done_sd_s"].get<double>(), 0.0);
  ASSERT_EQ(j["jam_events"].size(), 1U);
  const double t_jam = j["jam_events"][0]["t_detect_s"].get<double>();
  EXPECT_GT(t_jam, 3.0);
  EXPECT_LT(t_jam, 4.0);
  EXPECT_NEAR(j["flow_kg_s"].get<double>(), kFlow, 0.05 * kFlow);
  EXPECT_EQ(j["model"]["kind"], "table");
  // The trace: the contract's columns, one row per tick, a status word per row.
  const auto t = dosekit::cli::CsvTable::read(trace);
  EXPECT_EQ(t.rows(), 801U);
  for (const char* c : {"t_s", "flow_kg_s", "flow_sd_kg_s", "t_done_est_s", "status"})
    EXPECT_TRUE(t.find(c)) << c;
  const auto st = t.require("status");
  int jammed = 0;
  for (std::size_t i = 0; i < t.rows(); ++i) jammed += t.field(i, st) == "jammed" ? 1 : 0;
  EXPECT_GT(jammed, 50);   // 3.3 .. ~4.2 s
  EXPECT_LT(jammed, 110);  // not the whole log
}

TEST(EstimateCli, ALogCutShortGivesThePredictionMadeAtItsLastTick) {
  // First 2.5 s of the log: no jam yet, so the estimator predicts 0.5 + 0.2/flow.
  std::ifstream in(kLog);
  std::string line, text;
  for (int i = 0; i < 252 && std::getline(in, line); ++i)
    text += line + "\n";  // header + 0..2.50 s
  const std::string cut = write_temp("cut.csv", text);
  const auto r = run_dosekit("estimate --samples " + cut + " --model table --table " + kTable +
                             " --target-mass 0.2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["ticks"], 251);
  const double t_done_true = 0.5 + 0.2 / kFlow;
  EXPECT_NEAR(j["t_done_est_s"].get<double>(), t_done_true, 0.05 * (t_done_true - 2.5));
  EXPECT_TRUE(j["jam_events"].empty());
}

TEST(EstimateCli, KiryaAndBeverlooPriorsRunWithTheModelsOptions) {
  for (const std::string model : {"--model kirya --mu 0.6 --a 0.01 --d 0.001",
                                  "--model beverloo --D 0.01 --d 0.001 --shape square"}) {
    const auto r =
        run_dosekit("estimate --samples " + kLog + " " + model + " --target-mass 0.2 --json");
    ASSERT_EQ(r.exit_code, 0) << model << r.err;
    const json j = json::parse(r.out);
    EXPECT_GT(j["model"]["rate_ref_kg_s"].get<double>(), 0.0);
    // Whatever the model's scale, the correction factor learns it and the flow is right.
    EXPECT_NEAR(j["flow_kg_s"].get<double>(), kFlow, 0.05 * kFlow) << model;
    EXPECT_EQ(j["jam_events"].size(), 1U) << model;
  }
}

TEST(EstimateCli, BadLogsExitTwoWithTheLineNumber) {
  const std::string base = "t_s,accel_m_s2,mass_kg,gate\n0,3.71,0,0\n0.01,3.71,0,1\n";
  const std::string unsorted = write_temp("unsorted.csv", base + "0.005,3.71,0.001,1\n");
  expect_usage_error(
      "estimate --samples " + unsorted + " --model table --table " + kTable + " --target-mass 0.1",
      "unsorted.csv:4");
  const std::string nonnum = write_temp("nonnum.csv", base + "0.02,abc,0.001,1\n");
  expect_usage_error(
      "estimate --samples " + nonnum + " --model table --table " + kTable + " --target-mass 0.1",
      "nonnum.csv:4: column 'accel_m_s2'");
  const std::string badgate = write_temp("badgate.csv", base + "0.02,3.71,0.001,2\n");
  expect_usage_error(
      "estimate --samples " + badgate + " --model table --table " + kTable + " --target-mass 0.1",
      "badgate.csv:4: column 'gate'");
  const std::string missing = write_temp("missing.csv", "t_s,accel_m_s2,gate\n0,3.71,0\n");
  expect_usage_error(
      "estimate --samples " + missing + " --model table --table " + kTable + " --target-mass 0.1",
      "missing column 'mass_kg'");
  const std::string ragged = write_temp("ragged.csv", base + "0.02,3.71\n");
  expect_usage_error(
      "estimate --samples " + ragged + " --model table --table " + kTable + " --target-mass 0.1",
      "ragged.csv:4: expected 4 fields");
  expect_usage_error(
      "estimate --samples /nonexistent.csv --model table --table " + kTable + " --target-mass 0.1",
      "cannot open");
  expect_usage_error("estimate --samples " + kLog + " --model table --table " + kTable,
                     "--target-mass");
  expect_usage_error(
      "estimate --samples " + kLog + " --model table --table " + kTable + " --target-mass -1",
      "--target-mass");
  expect_usage_error("estimate --samples " + kLog + " --model table --target-mass 0.1", "--table");
  expect_usage_error("estimate --samples " + kLog + " --model kirya --target-mass 0.1", "--mu");
  expect_usage_error("estimate --samples " + kLog + " --model table --table " + kTable +
                         " --target-mass 0.1 --bogus 1",
                     "--bogus");
  expect_usage_error("estimate --samples " + kLog + " --model table --table " + kTable +
                         " --target-mass 0.1 --jam-false-alarms 0",
                     "--jam-false-alarms");
  expect_usage_error("estimate --samples " + kLog + " --model table --table " + kTable +
                         " --target-mass 0.1 --force-sigma -1",
                     "--force-sigma");
}

TEST(EstimateCli, SmallMarsOutletStopIsReportedWithinOneSecondWithTheNoiseFromTheLog) {
  // Issue 23 as a new user ran it: a 2 mm outlet, 100 um grains on Mars (Beverloo: 0.305 g/s;
  // the log's flow is 0.5 g/s), load cell 0.05 g at 100 Hz, flow stopped at 5 s, log to 8 s,
  // no --mass-sigma. The old estimator assumed its 1 g default and reported no jam at all
  // (flow estimate decaying 0.49 -> 0.33 g/s); now the noise is measured in the log and the
  // stop is reported once, within 1 s, and held to the end.
  std::mt19937 rng(23);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::ostringstream log;
  log << "t_s,accel_m_s2,mass_kg,gate\n";
  double m = 0.0;
  for (int i = 0; i <= 800; ++i) {
    const double t = i * 0.01;
    const double t_prev = (i - 1) * 0.01;
    if (i > 0 && t_prev >= 0.5 - 1e-9 && t_prev < 5.0 - 1e-9) m += 5e-4 * 0.01;
    char row[128];
    std::snprintf(row, sizeof row, "%.2f,%.5f,%.9f,%d\n", t, 3.71 + 0.05 * n01(rng),
                  m + 5e-5 * n01(rng), t >= 0.5 - 1e-9 ? 1 : 0);
    log << row;
  }
  const std::string path = write_temp("mars_2mm.csv", log.str());
  const std::string trace = temp_path("mars_2mm_trace.csv");
  const auto r = run_dosekit("estimate --samples " + path +
                             " --model beverloo --D 0.002 --d 1e-4 --target-mass 0.01 --out " +
                             trace + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["mass_sigma_from"], "log");
  EXPECT_NEAR(j["mass_sigma_kg"].get<double>(), 5e-5, 1e-5);
  ASSERT_EQ(j["jam_events"].size(), 1U) << j.dump();
  const double t_jam = j["jam_events"][0]["t_detect_s"].get<double>();
  EXPECT_GT(t_jam, 5.0);
  EXPECT_LT(t_jam, 6.0);
  EXPECT_EQ(j["health"], "jammed");
  const auto t = dosekit::cli::CsvTable::read(trace);
  const auto ct = t.require("t_s"), st = t.require("status");
  for (std::size_t i = 0; i < t.rows(); ++i) {
    const double ti = t.number(i, ct);
    if (ti < 5.0) EXPECT_NE(t.field(i, st), "jammed") << ti;
    if (ti >= t_jam) EXPECT_EQ(t.field(i, st), "jammed") << ti;
  }
}

TEST(PacketCli, EncodeProducesTheGoldenPacket) {
  // Golden bytes computed independently (bit-by-bit CRC in Python, docs/estimator.md).
  auto r = run_dosekit("packet encode --apid 0x123 --type tm --seq 5 --data 010203");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "0123c0050004010203de98\n");
  r = run_dosekit(
      "packet encode --apid 2047 --type tc --seq 16383 --seq-flags 1 --sec-hdr --data '' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["hex"].get<std::string>().substr(0, 12), "1fff7fff0001");
  EXPECT_EQ(j["length"], 8);
}

TEST(PacketCli, DecodeReportsEveryHeaderFieldAndTheCrcVerdict) {
  auto r = run_dosekit("packet decode 0123c0050004010203de98 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  json j = json::parse(r.out);
  EXPECT_EQ(j["version"], 0);
  EXPECT_EQ(j["type"], "tm");
  EXPECT_EQ(j["sec_hdr"], false);
  EXPECT_EQ(j["apid"], 0x123);
  EXPECT_EQ(j["seq_flags"], 3);
  EXPECT_EQ(j["seq_count"], 5);
  EXPECT_EQ(j["data_length"], 4);
  EXPECT_EQ(j["crc_ok"], true);
  EXPECT_EQ(j["payload_hex"], "010203");
  // A CRC mismatch still prints the header, with crc_ok = false, but exits 2 with one line.
  r = run_dosekit("packet decode 0123c0050004010203de99 --json");
  ASSERT_EQ(r.exit_code, 2) << r.err;
  j = json::parse(r.out);
  EXPECT_EQ(j["crc_ok"], false);
  EXPECT_EQ(j["crc_computed"], "de98");
  EXPECT_NE(r.err.find("CRC mismatch: received de99, computed de98"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  // Header flags the HIL link does not allow: fields printed, exit 2 naming the flag.
  for (const auto& [opts, needle] :
       {std::pair<std::string, std::string>{"--seq-flags 1", "sequence flags 1"},
        {"--sec-hdr", "secondary header"}}) {
    r = run_dosekit("packet encode --apid 42 --type tm --data cafe " + opts);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto d = run_dosekit("packet decode " + r.out.substr(0, r.out.size() - 1) + " --json");
    EXPECT_EQ(d.exit_code, 2) << opts;
    EXPECT_EQ(json::parse(d.out)["crc_ok"], true) << opts;
    EXPECT_NE(d.err.find(needle), std::string::npos) << d.err;
  }
  // encode -> decode round trip through the executable.
  r = run_dosekit("packet encode --apid 42 --type tc --seq 9 --data cafe");
  ASSERT_EQ(r.exit_code, 0);
  std::string hex = r.out.substr(0, r.out.size() - 1);
  j = json::parse(run_dosekit("packet decode " + hex + " --json").out);
  EXPECT_EQ(j["type"], "tc");
  EXPECT_EQ(j["apid"], 42);
  EXPECT_EQ(j["seq_count"], 9);
  EXPECT_EQ(j["payload_hex"], "cafe");
}

TEST(PacketCli, MalformedPacketsAndBadOptionsExitTwoNamingTheFault) {
  expect_usage_error("packet decode 0123c0050004010203de --json", "length field 4");
  expect_usage_error("packet decode 0123c005 --json", "shorter than header + CRC");
  expect_usage_error("packet decode 2123c0050004010203de98", "version 1");
  expect_usage_error("packet decode 0123zz", "not a hex digit");
  expect_usage_error("packet decode 0123c", "odd number of hex digits");
  expect_usage_error("packet encode --apid 2048 --type tm --data 00", "--apid");
  expect_usage_error("packet encode --apid 1 --type xx --data 00", "--type");
  expect_usage_error("packet encode --apid 1 --data 00", "--type");
  expect_usage_error("packet encode --apid 1 --type tm --seq 16384 --data 00", "--seq");
  expect_usage_error("packet encode --apid 1 --type tm", "--data");
  expect_usage_error("packet", "decode or encode");
}

TEST(TableHeaderCli, CheckedInGeneratedHeaderIsUpToDate) {
  // Regenerates flightlib/include/dosekit/flight/generated/example_flow_table.hpp from its CSV;
  // any difference (a changed CSV, a changed generator) fails until the header is regenerated:
  //   dosekit table-header tests/data/estimator/example_table.csv --name example
  //     > flightlib/include/dosekit/flight/generated/example_flow_table.hpp
  const auto r = run_dosekit("table-header " + kTable + " --name example");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string checked_in =
      read_file(kSrc + "/flightlib/include/dosekit/flight/generated/example_flow_table.hpp");
  EXPECT_EQ(r.out, checked_in) << "regenerate the header (command in this test's comment)";
  EXPECT_EQ(r.out.rfind("// generated by dosekit table-header, do not edit", 0), 0U);
}

TEST(TableHeaderCli, SortsRowsAndReportsProvenanceInJson) {
  const std::string p = write_temp(
      "unsorted_table.csv",
      "# from a sweep\ng_m_s2,mass_rate_kg_s,runs\n9.81,0.04,3\n1.62,0.016,3\n3.71,0.024,3\n");
  const auto r = run_dosekit("table-header " + p + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["points"], 3);
  EXPECT_EQ(j["name"], "unsorted_table");
  EXPECT_EQ(j["g_min_m_s2"], 1.62);
  EXPECT_EQ(j["g_max_m_s2"], 9.81);
  const std::string h = j["header"];
  EXPECT_LT(h.find("1.6200000000000001"), h.find("3.71"));
  EXPECT_LT(h.find("3.71"), h.find("9.8100000000000005"));
  EXPECT_NE(h.find(j["fnv1a64"].get<std::string>()), std::string::npos);
  EXPECT_NE(h.find("source: unsorted_table.csv"), std::string::npos);
}

TEST(TableHeaderCli, BadTablesExitTwoWithTheLineNumber) {
  const std::string dup =
      write_temp("dup.csv", "g_m_s2,mass_rate_kg_s\n1.62,0.01\n3.71,0.02\n1.62,0.011\n");
  expect_usage_error("table-header " + dup, "dup.csv:4: g_m_s2 1.6200000000000001 repeats line 2");
  const std::string neg = write_temp("neg.csv", "g_m_s2,mass_rate_kg_s\n1.62,0.01\n3.71,-0.02\n");
  expect_usage_error("table-header " + neg, "neg.csv:3: mass_rate_kg_s must be >= 0");
  const std::string zero = write_temp("zero.csv", "g_m_s2,mass_rate_kg_s\n0,0.01\n3.71,0.02\n");
  expect_usage_error("table-header " + zero, "zero.csv:2: g_m_s2 must be > 0");
  const std::string text = write_temp("text.csv", "g_m_s2,mass_rate_kg_s\n1.62,0.01\n3.71,fast\n");
  expect_usage_error("table-header " + text, "text.csv:3: column 'mass_rate_kg_s'");
  const std::string one = write_temp("one.csv", "g_m_s2,mass_rate_kg_s\n1.62,0.01\n");
  expect_usage_error("table-header " + one, "at least 2 points");
  std::string big = "g_m_s2,mass_rate_kg_s\n";
  for (int i = 1; i <= 65; ++i) big += std::to_string(i) + ",0.01\n";
  expect_usage_error("table-header " + write_temp("big.csv", big), "at most 64 points, got 65");
  const std::string nocol = write_temp("nocol.csv", "g,rate\n1,2\n");
  expect_usage_error("table-header " + nocol, "missing column 'g_m_s2'");
  expect_usage_error("table-header " + kTable + " --name 9lives", "--name");
  expect_usage_error("table-header", "expected one table file");
}

TEST(CsvTable, SkipsCommentsAndBlankLinesButCountsThemInLineNumbers) {
  const auto t = dosekit::cli::CsvTable::parse("# c\n\na, b\r\n1, 2\r\n\n# x\n3,zz\n", "mem.csv");
  ASSERT_EQ(t.rows(), 2U);
  EXPECT_EQ(t.columns()[1], "b");
  EXPECT_EQ(t.line(0), 4U);
  EXPECT_EQ(t.line(1), 7U);
  EXPECT_DOUBLE_EQ(t.number(0, 1), 2.0);
  try {
    (void)t.number(1, 1);
    FAIL() << "expected a UsageError";
  } catch (const dosekit::cli::UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("mem.csv:7: column 'b'"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)dosekit::cli::CsvTable::parse("a,a\n", "m"), dosekit::cli::UsageError);
  EXPECT_THROW((void)dosekit::cli::CsvTable::parse("", "m"), dosekit::cli::UsageError);
  EXPECT_EQ(dosekit::cli::fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(dosekit::cli::fnv1a64("a"), 0xaf63dc4c8601ec8cULL);  // published FNV-1a 64 test vector
}

}  // namespace
