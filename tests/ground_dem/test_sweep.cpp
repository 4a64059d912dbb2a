// Sweep machinery without the DEM engine: case keys, the per-g table (Student t), the Beverloo
// fit (GSL nlinear vs closed forms), the SQLite store (refusals, no duplicates, concurrent
// writers), resume, and the sweep file reader. Runs with the deterministic fake runner.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "dosekit/dem/sweep/campaign.hpp"
#include "dosekit/dem/sweep/config.hpp"
#include "dosekit/dem/sweep/fit.hpp"
#include "dosekit/dem/sweep/run.hpp"
#include "dosekit/dem/sweep/store.hpp"
#include "support/run_process.hpp"

namespace fs = std::filesystem;
using namespace dosekit::dem;

namespace {

/// A fresh, empty directory for one test.
fs::path temp_dir(const std::string& name) {
  fs::path p =
      fs::temp_directory_path() / ("dosekit_sweep_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
}

std::string bytes_of(const fs::path& p) {
  return dosekit::test::read_file(p.string());
}

FinishedCase finished(double g, std::uint64_t seed, double rate, std::optional<double> t_empty,
                      bool jammed = false) {
  FinishedCase c;
  c.spec = CaseSpec{"fig8", {}, g, seed};
  c.outcome.mass_rate_kg_s = rate;
  c.outcome.t_empty_s = t_empty;
  c.outcome.jammed = jammed;
  return c;
}

void expect_same_table(const std::vector<TableRow>& a, const std::vector<TableRow>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].g_m_s2, b[i].g_m_s2);
    EXPECT_EQ(a[i].mass_rate_kg_s, b[i].mass_rate_kg_s);  // bit-identical, not just close
    EXPECT_EQ(a[i].mass_rate_ci95_kg_s, b[i].mass_rate_ci95_kg_s);
    EXPECT_EQ(a[i].t_empty_s, b[i].t_empty_s);
    EXPECT_EQ(a[i].jam_fraction, b[i].jam_fraction);
    EXPECT_EQ(a[i].runs, b[i].runs);
  }
}

const std::vector<double> kLevels = {1.62, 3.71, 9.81};

}  // namespace

// --- keys and plans ---------------------------------------------------------------------------

TEST(SweepCase, KeyHoldsEveryInputInCanonicalOrder) {
  CaseSpec a{"fig8", {{"particles", "600"}, {"friction", "0.5"}}, 1.62, 3};
  EXPECT_EQ(a.key(),
            "scenario=fig8;flags={friction=0.5;particles=600};g=1.6200000000000001;seed=3");
  CaseSpec b = a;
  b.seed = 4;
  EXPECT_NE(a.key(), b.key());
  b = a;
  b.run_flags["friction"] = "0.6";
  EXPECT_NE(a.key(), b.key());
  EXPECT_EQ(canonical_value("1e-3"), canonical_value("0.001"));
  EXPECT_EQ(canonical_value("600"), "600");
  EXPECT_EQ(canonical_value("hertz"), "hertz");
}

TEST(SweepCase, PlanIsGMajorWithSeedsFromTheBase) {
  const auto cases = plan_cases("slot", {}, {1.0, 2.0}, 3, 5);
  ASSERT_EQ(cases.size(), 6u);
  EXPECT_EQ(cases[0].g_m_s2, 1.0);
  EXPECT_EQ(cases[0].seed, 5u);
  EXPECT_EQ(cases[2].seed, 7u);
  EXPECT_EQ(cases[3].g_m_s2, 2.0);
  EXPECT_EQ(cases[3].seed, 5u);
  EXPECT_THROW((void)plan_cases("slot", {}, {1.0}, 0), std::invalid_argument);
  EXPECT_THROW((void)plan_cases("slot", {}, {-1.0}, 1), std::invalid_argument);
}

// --- the table --------------------------------------------------------------------------------

TEST(SweepTable, StudentQuantilesMatchPublishedValues) {
  // Two-sided 95 % points of Student's t (any statistics table).
  EXPECT_NEAR(student_t975(1), 12.706204736174698, 1e-9);
  EXPECT_NEAR(student_t975(2), 4.302652729749464, 1e-9);
  EXPECT_NEAR(student_t975(9), 2.2621571627982053, 1e-9);
}

TEST(SweepTable, AggregatesSeedsPerGByHand) {
  // g = 1: rates 1, 2, 3 -> mean 2, sd 1, ci = t(2)·1/√3; one more run jammed.
  // g = 2: one run -> no interval.
  std::vector<FinishedCase> cases = {
      finished(1.0, 1, 1.0, 10.0), finished(2.0, 1, 5.0, std::nullopt), finished(1.0, 2, 2.0, 20.0),
      finished(1.0, 3, 3.0, std::nullopt), finished(1.0, 4, 0.0, std::nullopt, true)};
  const auto rows = aggregate_table(cases);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].g_m_s2, 1.0);
  EXPECT_EQ(rows[0].runs, 4);
  EXPECT_DOUBLE_EQ(rows[0].mass_rate_kg_s, 2.0);
  EXPECT_NEAR(rows[0].mass_rate_ci95_kg_s, 4.302652729749464 / std::sqrt(3.0), 1e-12);
  EXPECT_DOUBLE_EQ(rows[0].t_empty_s, 15.0);
  EXPECT_DOUBLE_EQ(rows[0].jam_fraction, 0.25);
  EXPECT_EQ(rows[1].runs, 1);
  EXPECT_DOUBLE_EQ(rows[1].mass_rate_kg_s, 5.0);
  EXPECT_TRUE(std::isnan(rows[1].mass_rate_ci95_kg_s));
  EXPECT_TRUE(std::isnan(rows[1].t_empty_s));
  EXPECT_EQ(rows[1].jam_fraction, 0.0);
}

TEST(SweepTable, AllJammedLevelHasZeroRateAndFullJamFraction) {
  const auto rows = aggregate_table(
      {finished(0.5, 1, 0.0, std::nullopt, true), finished(0.5, 2, 0.0, std::nullopt, true)});
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].mass_rate_kg_s, 0.0);
  EXPECT_EQ(rows[0].jam_fraction, 1.0);
  EXPECT_EQ(rows[0].runs, 2);
}

TEST(SweepTable, CsvHasTheContractHeaderAndRoundTripsNumbers) {
  const fs::path dir = temp_dir("csv");
  const auto rows =
      aggregate_table({finished(1.62, 1, 0.1 + 0.2, 7.0), finished(1.62, 2, 0.3, 8.0)});
  write_table_csv((dir / "t.csv").string(), rows);
  std::ifstream f(dir / "t.csv");
  std::string header, line;
  std::getline(f, header);
  std::getline(f, line);
  EXPECT_EQ(header, "g_m_s2,mass_rate_kg_s,mass_rate_ci95_kg_s,t_empty_s,jam_fraction,runs");
  EXPECT_EQ(std::strtod(line.c_str(), nullptr), 1.62);
  const std::string second = line.substr(line.find(',') + 1);
  EXPECT_EQ(std::strtod(second.c_str(), nullptr), rows[0].mass_rate_kg_s);
  EXPECT_EQ(line.substr(line.rfind(',') + 1), "2");
}

// --- the Beverloo fit -------------------------------------------------------------------------

TEST(SweepFit, RecoversTheLawFromExactData) {
  BeverlooGeometry geo{1856.0, 10e-3, 1e-3, 1.5, OrificeForm::circle, 0.0};
  std::vector<RatePoint> pts;
  for (double g : {1.62, 3.71, 9.81, 19.6}) pts.push_back({g, 0.58 * geo.factor() * std::sqrt(g)});
  const BeverlooFit f = fit_beverloo(pts, geo);
  EXPECT_EQ(f.status, "ok");
  EXPECT_EQ(f.points, 4);
  EXPECT_NEAR(f.c_half, 0.58, 1e-10);
  EXPECT_NEAR(f.c_free, 0.58, 1e-8);
  EXPECT_NEAR(f.g_exponent, 0.5, 1e-8);
  EXPECT_LT(f.rms_residual_kg_s, 1e-12);
}

TEST(SweepFit, RecoversAnotherExponentAndTheSquareForm) {
  BeverlooGeometry geo{1856.0, 10e-3, 1e-3, 1.4, OrificeForm::square, 0.0};
  EXPECT_NEAR(geo.factor(), 4.0 / 3.14159265358979323846 * 1856.0 * std::pow(10e-3 - 1.4e-3, 2.5),
              1e-15);
  std::vector<RatePoint> pts;
  for (double g : {0.5, 1.62, 3.71, 9.81})
    pts.push_back({g, 0.7 * geo.factor() * std::pow(g, 0.4)});
  const BeverlooFit f = fit_beverloo(pts, geo);
  EXPECT_NEAR(f.g_exponent, 0.4, 1e-8);
  EXPECT_NEAR(f.c_free, 0.7, 1e-8);
}

TEST(SweepFit, HalfExponentFitEqualsTheClosedFormWithItsStandardError) {
  // With n fixed the model is linear in C: C = Σxy/Σx², se² = s²/Σx², s² = SSR/(N−1).
  BeverlooGeometry geo{1856.0, 10e-3, 1e-3, 1.5, OrificeForm::circle, 0.0};
  const std::vector<RatePoint> pts = {
      {1.0, 0.0090}, {1.0, 0.0095}, {4.0, 0.0180}, {4.0, 0.0195}, {9.0, 0.0270}};
  double sxy = 0, sxx = 0;
  for (const auto& p : pts) {
    const double x = geo.factor() * std::sqrt(p.g_m_s2);
    sxy += x * p.mass_rate_kg_s;
    sxx += x * x;
  }
  const double c = sxy / sxx;
  double ssr = 0;
  for (const auto& p : pts) {
    const double r = c * geo.factor() * std::sqrt(p.g_m_s2) - p.mass_rate_kg_s;
    ssr += r * r;
  }
  const BeverlooFit f = fit_beverloo(pts, geo);
  EXPECT_NEAR(f.c_half, c, 1e-12 * c);
  EXPECT_NEAR(f.c_half_se, std::sqrt(ssr / 4.0 / sxx), 1e-9 * f.c_half_se);
}

TEST(SweepFit, FreeFitIsAStationaryMinimumOfTheSquaredResiduals) {
  // Independent of GSL: the gradient of SSR vanishes at the fit and any nudge increases SSR.
  BeverlooGeometry geo{1856.0, 10e-3, 1e-3, 1.5, OrificeForm::circle, 0.0};
  const std::vector<RatePoint> pts = {{1.62, 0.0155}, {1.62, 0.0161}, {3.71, 0.0240},
                                      {3.71, 0.0229}, {9.81, 0.0370}, {9.81, 0.0385}};
  const BeverlooFit f = fit_beverloo(pts, geo);
  auto ssr = [&](double c, double n) {
    double s = 0;
    for (const auto& p : pts) {
      const double r = c * geo.factor() * std::pow(p.g_m_s2, n) - p.mass_rate_kg_s;
      s += r * r;
    }
    return s;
  };
  const double s0 = ssr(f.c_free, f.g_exponent);
  for (double dc : {-1e-4, 1e-4}) EXPECT_GT(ssr(f.c_free + dc, f.g_exponent), s0);
  for (double dn : {-1e-4, 1e-4}) EXPECT_GT(ssr(f.c_free, f.g_exponent + dn), s0);
  EXPECT_GT(f.g_exponent_se, 0.0);
  EXPECT_GT(f.c_free_se, 0.0);
  EXPECT_NEAR(f.g_exponent, 0.5, 3.0 * f.g_exponent_se + 0.05);
}

TEST(SweepFit, OneLevelGivesNoExponentAndBadGeometryIsRefused) {
  BeverlooGeometry geo{1856.0, 10e-3, 1e-3, 1.5, OrificeForm::circle, 0.0};
  const BeverlooFit f = fit_beverloo({{9.81, 0.04}, {9.81, 0.041}}, geo);
  EXPECT_TRUE(std::isfinite(f.c_half));
  EXPECT_TRUE(std::isnan(f.g_exponent));
  EXPECT_NE(f.status.find("one g level"), std::string::npos);
  geo.grain_diameter_m = 8e-3;  // D - k d < 0
  EXPECT_THROW((void)fit_beverloo({{9.81, 0.04}}, geo), std::invalid_argument);
}

// --- the store --------------------------------------------------------------------------------

TEST(SweepStore, StoresEachCaseOnceAndReadsItBackExactly) {
  const fs::path dir = temp_dir("store");
  const std::string db = (dir / "s.sqlite").string();
  CaseSpec spec{"fig8", {{"particles", "600"}}, 3.71, 2};
  CaseOutcome o;
  o.mass_rate_kg_s = 0.1 + 0.2;
  o.mass_rate_ci95_kg_s = 1.0 / 3.0;
  o.t_empty_s = std::nullopt;
  o.jammed = true;
  o.particles = 600;
  o.wall_s = 1.25;
  o.inputs_json = R"({"a":1})";
  o.result_json = R"({"b":2})";
  {
    SweepStore store(db);
    EXPECT_FALSE(store.contains(spec.key()));
    EXPECT_TRUE(store.insert(spec, o, "v1"));
    EXPECT_FALSE(store.insert(spec, o, "v1"));  // UNIQUE key: no duplicate
    EXPECT_EQ(store.size(), 1);
  }
  SweepStore again(db);
  ASSERT_TRUE(again.contains(spec.key()));
  const auto back = again.find(spec.key());
  ASSERT_TRUE(back);
  EXPECT_EQ(back->mass_rate_kg_s, o.mass_rate_kg_s);
  EXPECT_EQ(back->mass_rate_ci95_kg_s, o.mass_rate_ci95_kg_s);
  EXPECT_FALSE(back->t_empty_s);
  EXPECT_TRUE(back->jammed);
  EXPECT_EQ(back->particles, 600);
  EXPECT_EQ(back->inputs_json, o.inputs_json);
  EXPECT_EQ(back->result_json, o.result_json);
  EXPECT_EQ(again.integrity_check(), "ok");
}

TEST(SweepStore, RefusesAFileThatIsNotADatabaseAndLeavesItUntouched) {
  const fs::path dir = temp_dir("garbage");
  const fs::path p = dir / "notes.sqlite";
  std::string junk = "these are my notes, not a database\n";
  for (int i = 0; i < 200; ++i) junk += "line " + std::to_string(i) + " of important text\n";
  write_file(p, junk);
  try {
    SweepStore s(p.string());
    FAIL() << "opened a text file as a store";
  } catch (const StoreRefused& e) {
    EXPECT_NE(std::string(e.what()).find("notes.sqlite"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not a valid SQLite database"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(bytes_of(p), junk);
}

TEST(SweepStore, RefusesAForeignDatabaseAndLeavesItUntouched) {
  const fs::path dir = temp_dir("foreign");
  for (int variant = 0; variant < 2; ++variant) {
    const fs::path p = dir / ("other" + std::to_string(variant) + ".db");
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(p.string().c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "CREATE TABLE people(name TEXT); INSERT INTO people VALUES('ada');",
                           nullptr, nullptr, nullptr),
              SQLITE_OK);
    if (variant == 1) {
      ASSERT_EQ(sqlite3_exec(db, "PRAGMA application_id=1234", nullptr, nullptr, nullptr),
                SQLITE_OK);
    }
    sqlite3_close(db);
    const std::string before = bytes_of(p);
    try {
      SweepStore s(p.string());
      FAIL() << "opened a foreign database";
    } catch (const StoreRefused& e) {
      EXPECT_NE(std::string(e.what()).find("another application"), std::string::npos) << e.what();
    }
    EXPECT_EQ(bytes_of(p), before);
  }
}

TEST(SweepStore, RefusesACorruptedStoreAndLeavesItUntouched) {
  const fs::path dir = temp_dir("corrupt");
  const std::string db = (dir / "s.sqlite").string();
  {
    SweepStore store(db);
    auto runner = make_fake_runner({});
    (void)run_sweep(plan_cases("fig8", {}, kLevels, 20), store, runner);
  }
  std::string bytes = bytes_of(db);
  ASSERT_GT(bytes.size(), 3u * 4096u);
  for (std::size_t i = 4096 + 100; i < 2 * 4096; ++i) bytes[i] = static_cast<char>(0xA5);  // page 2
  write_file(db, bytes);
  EXPECT_THROW(SweepStore s(db), StoreRefused);
  EXPECT_EQ(bytes_of(db), bytes);
}

TEST(SweepStore, RefusesAnotherSchemaVersion) {
  const fs::path dir = temp_dir("version");
  const std::string db = (dir / "s.sqlite").string();
  { SweepStore store(db); }
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw, "PRAGMA user_version=99", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(raw);
  try {
    SweepStore s(db);
    FAIL();
  } catch (const StoreRefused& e) {
    EXPECT_NE(std::string(e.what()).find("schema version 99"), std::string::npos) << e.what();
  }
}

TEST(SweepStore, AcceptsAnEmptyFileAsANewStore) {
  const fs::path dir = temp_dir("empty");
  write_file(dir / "e.sqlite", "");
  SweepStore s((dir / "e.sqlite").string());
  EXPECT_EQ(s.size(), 0);
}

// --- running and resuming ---------------------------------------------------------------------

TEST(SweepRun, RerunSkipsFinishedCases) {
  const fs::path dir = temp_dir("rerun");
  SweepStore store((dir / "s.sqlite").string());
  const auto cases = plan_cases("fig8", {}, kLevels, 4);
  auto runner = make_fake_runner({});
  const SweepCounts first = run_sweep(cases, store, runner);
  EXPECT_EQ(first.total, 12);
  EXPECT_EQ(first.run, 12);
  EXPECT_EQ(first.skipped, 0);
  const SweepCounts second = run_sweep(cases, store, runner);
  EXPECT_EQ(second.run, 0);
  EXPECT_EQ(second.skipped, 12);
  EXPECT_EQ(store.size(), 12);
}

TEST(SweepRun, ResumeAfterAFailureGivesTheUninterruptedTable) {
  const fs::path dir = temp_dir("resume");
  const auto cases = plan_cases("fig8", {}, kLevels, 5);
  auto fake = make_fake_runner({});
  SweepStore whole((dir / "whole.sqlite").string());
  (void)run_sweep(cases, whole, fake);

  SweepStore broken((dir / "broken.sqlite").string());
  int calls = 0;
  CaseRunner failing = [&](const CaseSpec& s) {
    if (++calls == 8) throw std::runtime_error("node lost");
    return fake(s);
  };
  EXPECT_THROW((void)run_sweep(cases, broken, failing), std::runtime_error);
  EXPECT_EQ(broken.size(), 7);
  const SweepCounts resumed = run_sweep(cases, broken, fake);
  EXPECT_EQ(resumed.skipped, 7);
  EXPECT_EQ(resumed.run, 8);
  expect_same_table(aggregate_table(collect_finished(cases, whole)),
                    aggregate_table(collect_finished(cases, broken)));
}

TEST(SweepRun, ConcurrentWritersNeitherCorruptNorDuplicate) {
  const fs::path dir = temp_dir("concurrent");
  const std::string db = (dir / "s.sqlite").string();
  const auto cases = plan_cases("fig8", {}, kLevels, 10);
  { SweepStore create(db); }
  SweepCounts counts[3];
  std::vector<std::thread> writers;
  for (int w = 0; w < 3; ++w) {
    writers.emplace_back([&, w] {
      SweepStore store(db);  // one connection each, as separate processes would have
      counts[w] = run_sweep(cases, store, make_fake_runner({}));
    });
  }
  for (auto& t : writers) t.join();
  SweepStore check(db);
  EXPECT_EQ(check.size(), 30);
  EXPECT_EQ(check.integrity_check(), "ok");
  for (const auto& c : counts) EXPECT_EQ(c.run + c.skipped, 30);
  EXPECT_GE(counts[0].run + counts[1].run + counts[2].run, 30);
  SweepStore single((dir / "single.sqlite").string());
  (void)run_sweep(cases, single, make_fake_runner({}));
  expect_same_table(aggregate_table(collect_finished(cases, single)),
                    aggregate_table(collect_finished(cases, check)));
}

TEST(SweepRun, FakeRunnerIsDeterministicPerCase) {
  auto fake = make_fake_runner({});
  CaseSpec a{"fig8", {}, 3.71, 1};
  CaseSpec b{"fig8", {}, 3.71, 2};
  EXPECT_EQ(fake(a).mass_rate_kg_s, make_fake_runner({})(a).mass_rate_kg_s);
  EXPECT_NE(fake(a).mass_rate_kg_s, fake(b).mass_rate_kg_s);
  FakeRunnerParams exact;
  exact.noise_rel = 0.0;
  EXPECT_DOUBLE_EQ(make_fake_runner(exact)(a).mass_rate_kg_s,
                   0.58 * exact.geometry.factor() * std::sqrt(3.71));
}

// --- the sweep file ---------------------------------------------------------------------------

TEST(SweepConfig, ReadsEveryKey) {
  const fs::path dir = temp_dir("toml_ok");
  write_file(dir / "s.toml",
             "scenario = \"slot\"\ng = [1.62, 3.71, 9.81]\nseeds = 3\nseed_base = 10\n"
             "db = \"r.sqlite\"\nexport = \"t.csv\"\nbeverloo_k = 1.4\n[run]\nparticles = 600\n"
             "diameter_m = 1e-3\ncontact = \"hertz\"\n");
  const SweepConfig c =
      load_sweep_toml((dir / "s.toml").string(), {"particles", "diameter_m", "contact"});
  EXPECT_EQ(*c.scenario, "slot");
  EXPECT_EQ(c.g_levels_m_s2->size(), 3u);
  EXPECT_EQ(*c.seeds, 3);
  EXPECT_EQ(*c.seed_base, 10);
  EXPECT_EQ(*c.db, "r.sqlite");
  EXPECT_EQ(*c.export_csv, "t.csv");
  EXPECT_DOUBLE_EQ(*c.beverloo_k, 1.4);
  EXPECT_EQ(c.run_flags.at("particles"), "600");
  EXPECT_EQ(c.run_flags.at("diameter_m"), "0.001");
  EXPECT_EQ(c.run_flags.at("contact"), "hertz");
  EXPECT_EQ(c.run_flag_lines.at("contact"), 11);
}

TEST(SweepConfig, BadKeysAreNamedWithTheirLine) {
  const fs::path dir = temp_dir("toml_bad");
  struct Case {
    std::string text;
    std::string expected;
  };
  const std::vector<Case> bad = {
      {"seeds = 3\ngravity = [1.0]\n", "s.toml:2: unknown key 'gravity'"},
      {"seeds = 3\n[run]\nparticles = 5\nbogus = 1\n", "s.toml:4: unknown key 'run.bogus'"},
      {"seeds = \"three\"\n", "s.toml:1: key 'seeds' must be an integer"},
      {"g = [1.0, -2.0]\n", "s.toml:1: key 'g': every level must be > 0"},
      {"g = []\n", "key 'g' must be a non-empty array"},
      {"seeds = 0\n", "key 'seeds' must be >= 1"},
      {"seeds = 3\nscenario = fig8\n", "s.toml:2:"},  // TOML syntax error
  };
  for (const auto& c : bad) {
    write_file(dir / "s.toml", c.text);
    try {
      (void)load_sweep_toml((dir / "s.toml").string(), {"particles"});
      ADD_FAILURE() << "accepted: " << c.text;
    } catch (const SweepConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(c.expected), std::string::npos)
          << "got: " << e.what() << "\nexpected: " << c.expected;
    }
  }
}
