// `dosekit dem sweep` end to end, as real subprocesses: the JSON contract, resume after SIGKILL,
// refusal of corrupted or foreign stores, bad sweep files, concurrent processes, 2 MPI ranks.
// Most use the documented test hook `--runner fake` (a deterministic Beverloo law) so that
// they take milliseconds; one small real-DEM sweep checks the wiring to run_case.
#include <gtest/gtest.h>

#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "dosekit/dem/sweep/store.hpp"
#include "support/run_process.hpp"

namespace fs = std::filesystem;
using dosekit::test::read_file;
using dosekit::test::run_dosekit;
using dosekit::test::run_process;
using nlohmann::json;

namespace {

fs::path temp_dir(const std::string& name) {
  fs::path p =
      fs::temp_directory_path() / ("dosekit_sweepcli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
}

const std::string kFake = "dem sweep --runner fake --g 1.62,3.71,9.81 --seeds 3 ";

json run_json(const std::string& args) {
  const auto r = run_dosekit(args + " --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return json::parse(r.out);
}

/// A usage error: exit 2, nothing on stdout, one line on stderr containing `needle`.
void expect_usage_error(const dosekit::test::ProcessResult& r, const std::string& needle) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find(needle), std::string::npos) << "stderr: " << r.err << "\nwanted: " << needle;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "more than one line: " << r.err;
}

}  // namespace

TEST(DemSweepCli, JsonReportsCountsTableFitAndWritesCsvWithSidecar) {
  const fs::path dir = temp_dir("json");
  const std::string db = (dir / "r.sqlite").string();
  const std::string csv = (dir / "table.csv").string();
  const json j = run_json(kFake + "--db " + db + " --export " + csv);
  EXPECT_EQ(j["cases_total"], 9);
  EXPECT_EQ(j["cases_run"], 9);
  EXPECT_EQ(j["cases_skipped"], 0);
  ASSERT_EQ(j["table"].size(), 3u);
  EXPECT_EQ(j["table"][0]["g_m_s2"], 1.62);
  EXPECT_EQ(j["table"][0]["runs"], 3);
  EXPECT_GT(j["table"][2]["mass_rate_kg_s"].get<double>(),
            j["table"][0]["mass_rate_kg_s"].get<double>());
  EXPECT_GT(j["table"][0]["mass_rate_ci95_kg_s"].get<double>(), 0.0);
  // The fake law is C = 0.58, n = 1/2 with 3 % noise: the fit must find them within its errors.
  const json& fit = j["fit"];
  EXPECT_EQ(fit["points"], 9);
  EXPECT_NEAR(fit["c_half"].get<double>(), 0.58, 4.0 * fit["c_half_se"].get<double>());
  EXPECT_NEAR(fit["g_exponent"].get<double>(), 0.5, 4.0 * fit["g_exponent_se"].get<double>());
  EXPECT_LT(fit["g_exponent_se"].get<double>(), 0.05);

  const std::string text = read_file(csv);
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "g_m_s2,mass_rate_kg_s,mass_rate_ci95_kg_s,t_empty_s,jam_fraction,runs");
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 4);
  const json side = json::parse(read_file((dir / "table.json").string()));
  EXPECT_EQ(side["table"], j["table"]);
  EXPECT_EQ(side["code_version"], j["code_version"]);
  // The sidecar is committed beside its table: it names no machine's directory.
  EXPECT_EQ(side["db"], "r.sqlite");
  EXPECT_EQ(side["csv"], "table.csv");

  // The same command again runs nothing and gives the same table.
  const json again = run_json(kFake + "--db " + db);
  EXPECT_EQ(again["cases_run"], 0);
  EXPECT_EQ(again["cases_skipped"], 9);
  EXPECT_EQ(again["table"], j["table"]);
}

TEST(DemSweepCli, ResumeAfterSigkillGivesTheUninterruptedTable) {
  const fs::path dir = temp_dir("kill");
  const json whole = run_json(kFake + "--db " + (dir / "whole.sqlite").string() + " --export " +
                              (dir / "whole.csv").string());

  const std::string db = (dir / "killed.sqlite").string();
  // The process SIGKILLs itself in the middle of its 5th case (after 4 committed cases).
  const auto killed = run_dosekit(kFake + "--db " + db + " --fake-kill-at 4 --json");
  EXPECT_EQ(killed.exit_code, 128 + 9) << killed.err;
  EXPECT_TRUE(killed.out.empty());
  {
    dosekit::dem::SweepStore store(db);
    EXPECT_EQ(store.size(), 4);
    EXPECT_EQ(store.integrity_check(), "ok");
  }
  // --export-only reports what the store holds and runs nothing.
  const json partial = run_json(kFake + "--db " + db + " --export-only");
  EXPECT_EQ(partial["cases_run"], 0);
  EXPECT_EQ(partial["cases_skipped"], 4);
  EXPECT_EQ(partial["cases_missing"], 5);
  EXPECT_EQ(partial["table"][0]["runs"], 3);
  EXPECT_EQ(partial["table"][1]["runs"], 1);
  const json resumed =
      run_json(kFake + "--db " + db + " --export " + (dir / "resumed.csv").string());
  EXPECT_EQ(resumed["cases_missing"], 0);
  EXPECT_EQ(resumed["cases_skipped"], 4);
  EXPECT_EQ(resumed["cases_run"], 5);
  EXPECT_EQ(resumed["table"], whole["table"]);
  EXPECT_EQ(resumed["fit"], whole["fit"]);
  EXPECT_EQ(read_file((dir / "resumed.csv").string()), read_file((dir / "whole.csv").string()));
  dosekit::dem::SweepStore store(db);
  EXPECT_EQ(store.size(), 9);  // nothing lost, nothing duplicated
}

TEST(DemSweepCli, CorruptedOrForeignDatabaseIsRefusedAndNeverOverwritten) {
  const fs::path dir = temp_dir("refuse");
  const fs::path text = dir / "notes.sqlite";
  std::string junk;
  for (int i = 0; i < 300; ++i) junk += "precious line " + std::to_string(i) + "\n";
  write_file(text, junk);
  expect_usage_error(run_dosekit(kFake + "--db " + text.string() + " --json"),
                     "--db " + text.string());
  EXPECT_EQ(read_file(text.string()), junk);

  const fs::path foreign = dir / "foreign.db";
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(foreign.string().c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "CREATE TABLE orders(id INTEGER); INSERT INTO orders VALUES(7);",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  const std::string before = read_file(foreign.string());
  const auto r = run_dosekit(kFake + "--db " + foreign.string() + " --json");
  expect_usage_error(r, "another application");
  EXPECT_EQ(read_file(foreign.string()), before);
  EXPECT_FALSE(fs::exists(foreign.string() + "-wal") &&
               fs::file_size(foreign.string() + "-wal") > 0);
}

TEST(DemSweepCli, BadSweepFileNamesTheKeyAndItsLine) {
  const fs::path dir = temp_dir("toml");
  write_file(dir / "s.toml", "g = [1.62, 9.81]\ngravity_scale = 2\nseeds = 2\n");
  expect_usage_error(run_dosekit("dem sweep --runner fake --config " + (dir / "s.toml").string() +
                                 " --db " + (dir / "r.sqlite").string()),
                     "s.toml:2: unknown key 'gravity_scale'");
  write_file(dir / "t.toml", "g = [1.62, 9.81]\nseeds = 2\n[run]\nparticles = 100\nsparkle = 1\n");
  expect_usage_error(run_dosekit("dem sweep --runner fake --config " + (dir / "t.toml").string() +
                                 " --db " + (dir / "r.sqlite").string()),
                     "t.toml:5: unknown key 'run.sparkle'");
  EXPECT_FALSE(fs::exists(dir / "r.sqlite"));
  // A good file runs, and the command line overrides it.
  write_file(dir / "ok.toml",
             "g = [1.62, 9.81]\nseeds = 2\ndb = \"" + (dir / "ok.sqlite").string() + "\"\n");
  const json j =
      run_json("dem sweep --runner fake --config " + (dir / "ok.toml").string() + " --seeds 3");
  EXPECT_EQ(j["cases_total"], 6);
}

TEST(DemSweepCli, BadOptionsAreNamed) {
  const fs::path dir = temp_dir("opts");
  const std::string db = " --db " + (dir / "r.sqlite").string();
  expect_usage_error(run_dosekit("dem sweep --runner fake --g 1.62,-1 --seeds 2" + db), "--g");
  expect_usage_error(run_dosekit("dem sweep --runner fake --g 1.62 --seeds 0" + db), "--seeds");
  expect_usage_error(run_dosekit("dem sweep --runner fake --seeds 2" + db), "--g");
  expect_usage_error(run_dosekit("dem sweep --runner fake --g 1 --seeds 2"), "--db");
  expect_usage_error(run_dosekit("dem sweep --runner fake --g 1 --seeds 2 --bogus 3" + db),
                     "--bogus");
  expect_usage_error(run_dosekit("dem sweep --runner magic --g 1 --seeds 2" + db), "--runner");
  expect_usage_error(run_dosekit("dem sweep --g 1 --seeds 2 --fake-kill-at 1" + db),
                     "--fake-kill-at");
  expect_usage_error(run_dosekit("dem sweep --g 1 --seeds 1 --friction -1" + db), "--friction");
  // The constant head reaches every case and is checked there, before the store is opened.
  expect_usage_error(run_dosekit("dem sweep --g 1 --seeds 1 --head 0.05" + db), "--head");
  expect_usage_error(run_dosekit("dem sweep --g 1 --seeds 1 --head 0.02 --particles 100" + db),
                     "needs at least");
  EXPECT_FALSE(fs::exists(dir / "r.sqlite"));
}

TEST(DemSweepCli, ConcurrentProcessesOnOneStoreNeitherCorruptNorDuplicate) {
  const fs::path dir = temp_dir("concurrent");
  const std::string db = (dir / "r.sqlite").string();
  const std::string cmd =
      std::string(DOSEKIT_EXE) + " dem sweep --runner fake --g 1,2,3,4 --seeds 8 --db " + db;
  const auto r = run_process("(" + cmd + " >/dev/null & " + cmd + " >/dev/null & " + cmd +
                             " >/dev/null & wait)");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const json j = run_json("dem sweep --runner fake --g 1,2,3,4 --seeds 8 --db " + db);
  EXPECT_EQ(j["cases_skipped"], 32);
  EXPECT_EQ(j["cases_run"], 0);
  dosekit::dem::SweepStore store(db);
  EXPECT_EQ(store.size(), 32);
  EXPECT_EQ(store.integrity_check(), "ok");
  const json single = run_json("dem sweep --runner fake --g 1,2,3,4 --seeds 8 --db " +
                               (dir / "one.sqlite").string());
  EXPECT_EQ(j["table"], single["table"]);
}

TEST(DemSweepCli, TwoMpiRanksGiveTheOneProcessTable) {
  if (run_process("command -v mpirun").exit_code != 0) GTEST_SKIP() << "mpirun not installed";
  const fs::path dir = temp_dir("mpi");
  const json serial = run_json(kFake + "--db " + (dir / "serial.sqlite").string());
  const auto r = run_process(
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
      "OMPI_MCA_rmaps_base_oversubscribe=1 "
      "mpirun --oversubscribe -np 2 " +
      std::string(DOSEKIT_EXE) + " " + kFake + "--db " + (dir / "mpi.sqlite").string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);  // rank 0 alone prints
  EXPECT_EQ(j["ranks"], 2);
  EXPECT_EQ(j["cases_run"], 9);
  EXPECT_EQ(j["table"], serial["table"]);
  EXPECT_EQ(j["fit"], serial["fit"]);
}

TEST(DemSweepCli, ExportedTableBecomesAFlightHeader) {
  const fs::path dir = temp_dir("header");
  const std::string csv = (dir / "moon_mars_earth.csv").string();
  (void)run_json(kFake + "--db " + (dir / "r.sqlite").string() + " --export " + csv);
  const auto r = run_dosekit("table-header " + csv + " --name sandstone_table --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json h = json::parse(r.out);
  EXPECT_EQ(h["points"], 3);
  EXPECT_EQ(h["g_min_m_s2"], 1.62);
  EXPECT_NE(h["header"].get<std::string>().find("sandstone_table"), std::string::npos);
}

TEST(DemSweepCli, SmallRealDemSweepStoresRunCaseResults) {
  // Two tiny coarse cases (40 grains, soft contacts) through the real engine: seconds, not
  // physics; it checks that run_case's inputs and results reach the store and the table.
  const fs::path dir = temp_dir("real");
  const std::string db = (dir / "real.sqlite").string();
  const std::string args =
      "dem sweep --scenario fig8 --g 3.71,9.81 --seeds 1 --particles 40 --stiffness 1000 "
      "--settle-t-max 0.1 --t-max 0.3 --db " +
      db;
  const json j = run_json(args);
  EXPECT_EQ(j["runner"], "dem");
  EXPECT_EQ(j["cases_run"], 2);
  ASSERT_EQ(j["table"].size(), 2u);
  EXPECT_EQ(j["run_flags"]["particles"], "40");
  EXPECT_EQ(j["run_flags"]["stiffness_n_m"], "1000");
  dosekit::dem::SweepStore store(db);
  ASSERT_EQ(store.size(), 2);
  for (std::size_t i = 0; i < 2; ++i) {
    const double g = j["table"][i]["g_m_s2"].get<double>();
    dosekit::dem::CaseSpec spec{"fig8",
                                {{"particles", "40"},
                                 {"settle_t_max_s", "0.10000000000000001"},
                                 {"stiffness_n_m", "1000"},
                                 {"t_max_s", "0.29999999999999999"}},
                                g,
                                1};
    const auto o = store.find(spec.key());
    ASSERT_TRUE(o) << spec.key();
    const json inputs = json::parse(o->inputs_json);
    EXPECT_EQ(inputs["particles"], 40);
    EXPECT_EQ(inputs["g_m_s2"], g);
    const json result = json::parse(o->result_json);
    EXPECT_EQ(j["table"][i]["runs"], 1);
    // 40 grains never give a steady window: the transient fit stays in the stored result but
    // the store and the table carry no rate (only a steady window's rate is a reference).
    ASSERT_FALSE(result["mass_rate_steady"].get<bool>());
    EXPECT_GT(result["mass_rate_kg_s"].get<double>(), 0.0);
    EXPECT_TRUE(std::isnan(o->mass_rate_kg_s));
    if (!o->jammed) EXPECT_TRUE(j["table"][i]["mass_rate_kg_s"].is_null()) << j["table"][i];
  }
  const json again = run_json(args + " --threads 2");  // threads are not part of a case
  EXPECT_EQ(again["cases_skipped"], 2);
  EXPECT_EQ(again["table"], j["table"]);
}
