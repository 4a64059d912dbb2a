// `dosekit demo` end to end with a tiny DEM bed: every part runs, writes its files and the
// report, and the numbers have the physics' shape (the scripts/run demo uses a larger bed).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "support/run_process.hpp"

namespace fs = std::filesystem;
using dosekit::test::read_file;
using dosekit::test::run_dosekit;
using nlohmann::json;

TEST(Demo, RunsModelsDemAndHilIntoOut) {
  const fs::path dir = fs::temp_directory_path() / "dosekit_test_demo";
  fs::remove_all(dir);
  const auto p = run_dosekit("demo --out " + dir.string() + " --particles 300 --threads 1 --json");
  ASSERT_EQ(p.exit_code, 0) << p.err;
  const json j = json::parse(p.out);

  ASSERT_EQ(j["models"]["bodies"].size(), 3u);
  const auto& rows = j["dem"]["rows"];
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0]["body"], "Earth");
  EXPECT_EQ(rows[2]["body"], "Moon");
  // One bed for all three: the same grains, and the rate falls with gravity.
  EXPECT_EQ(rows[0]["particles"], rows[1]["particles"]);
  EXPECT_EQ(rows[0]["particles"], rows[2]["particles"]);
  EXPECT_GT(rows[0]["particles"].get<int>(), 100);
  for (const auto& r : rows) {
    EXPECT_FALSE(r["jammed"].get<bool>()) << r.dump();
    if (r["porosity_measured"].get<bool>()) {  // a bed this thin may be too thin to measure
      EXPECT_GT(r["porosity"].get<double>(), 0.25) << r.dump();
      EXPECT_LT(r["porosity"].get<double>(), 0.6) << r.dump();
    } else {
      EXPECT_TRUE(r["porosity"].is_null());
      EXPECT_NEAR(r["bulk_density_kg_m3"].get<double>(), 2900 * (1 - 0.36), 1e-9);
    }
    EXPECT_GT(r["mass_rate_kg_s"].get<double>(), 0.0);
  }
  EXPECT_GT(rows[0]["mass_rate_kg_s"].get<double>(), rows[1]["mass_rate_kg_s"].get<double>());
  EXPECT_GT(rows[1]["mass_rate_kg_s"].get<double>(), rows[2]["mass_rate_kg_s"].get<double>());
  // Same bed, so the rate goes as sqrt(g) (Beverloo) to within the small bed's noise.
  const double ratio =
      rows[0]["mass_rate_kg_s"].get<double>() / rows[2]["mass_rate_kg_s"].get<double>();
  EXPECT_NEAR(ratio, std::sqrt(rows[0]["g_m_s2"].get<double>() / rows[2]["g_m_s2"].get<double>()),
              0.25);
  EXPECT_TRUE(j["hil"]["pass"].get<bool>()) << j["hil"].dump(2);
  EXPECT_EQ(j["hil"]["profile"], "parabolic-mars");

  for (const char* f : {"report.md", "models.csv", "dem_flow_table.csv", "dem_models_curve.csv",
                        "dem/Earth/bed.csv", "dem/Moon/discharge.csv", "dem/Mars/case.json",
                        "hil/trace.csv", "hil/summary.json"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  const std::string report = read_file((dir / "report.md").string());
  EXPECT_NE(report.find("## 2. DEM reference case"), std::string::npos);
  EXPECT_NE(report.find("parabolic-mars"), std::string::npos);
  EXPECT_NE(report.find("result: **pass**"), std::string::npos);
  EXPECT_EQ(report.find("nan"), std::string::npos) << report;
  fs::remove_all(dir);
}

TEST(Demo, BadOptionsNameTheOption) {
  for (const auto& [args, name] : std::initializer_list<std::pair<const char*, const char*>>{
           {"demo --particles 10", "--particles"},
           {"demo --threads 0", "--threads"},
           {"demo --fast", "--fast"}}) {
    const auto p = run_dosekit(args);
    EXPECT_EQ(p.exit_code, 2) << args;
    EXPECT_TRUE(p.out.empty()) << args;
    EXPECT_NE(p.err.find(name), std::string::npos) << args << ": " << p.err;
  }
}
