// `dosekit figures`: the analytical figures (2-5, 7) are written as PNG + CSV and their numbers
// have the paper's shape; a bad --only is refused before anything runs. (The DEM figures 9-11
// take minutes even with --quick; docs/validation.md has their measured run.)
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/run_process.hpp"

namespace fs = std::filesystem;
using dosekit::test::run_dosekit;
using nlohmann::json;

namespace {

std::vector<std::vector<double>> read_csv(const fs::path& p, std::string* header = nullptr) {
  std::ifstream f(p);
  std::string line;
  std::getline(f, line);
  if (header) *header = line;
  std::vector<std::vector<double>> rows;
  while (std::getline(f, line)) {
    std::vector<double> r;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) r.push_back(std::stod(cell));
    rows.push_back(r);
  }
  return rows;
}

}  // namespace

TEST(FiguresCli, AnalyticalFiguresHaveThePapersShape) {
  const fs::path dir = fs::temp_directory_path() / "dosekit_test_figures";
  fs::remove_all(dir);
  const auto p =
      run_dosekit("figures --out " + dir.string() + " --only fig2,fig3,fig4,fig5,fig7 --json");
  ASSERT_EQ(p.exit_code, 0) << p.err;
  const json j = json::parse(p.out);
  ASSERT_EQ(j["figures"].size(), 5u);
  for (const auto& f : j["figures"]) {
    for (const auto& png : f["png"]) EXPECT_GT(fs::file_size(png.get<std::string>()), 1000u) << png;
  }
  // Fig. 3: T_empty * Q is the same at every Q (T ∝ 1/Q), larger for the taller fill.
  const auto f3 = read_csv(dir / "fig3.csv");
  ASSERT_GT(f3.size(), 10u);
  for (const auto& r : f3) {
    EXPECT_NEAR(r[0] * r[1], f3[0][0] * f3[0][1], 1e-12 * f3[0][0] * f3[0][1]);
    EXPECT_GT(r[2], r[1]);
  }
  // Fig. 4: T_empty rises with the throat angle.
  const auto f4 = read_csv(dir / "fig4.csv");
  for (std::size_t i = 1; i < f4.size(); ++i) EXPECT_GT(f4[i][1], f4[i - 1][1]);
  // Fig. 5: the speed is largest at the exit (y = 0, the last row of the layer's way down).
  const auto f5 = read_csv(dir / "fig5.csv");
  double vmax = 0.0;
  for (const auto& r : f5) vmax = std::max(vmax, r[1]);
  double v_exit = 0.0, y_min = 1e9;
  for (const auto& r : f5) {
    if (r[0] < y_min) y_min = r[0], v_exit = r[1];
  }
  EXPECT_EQ(v_exit, vmax);
  // Fig. 7: with Q0 at the same mu every curve is sqrt(g/g0); with Q0 at mu = 0.3 the lower
  // friction lies higher.
  std::string header;
  const auto f7 = read_csv(dir / "fig7.csv", &header);
  ASSERT_EQ(header.substr(0, 9), "g_over_g0");
  for (const auto& r : f7) {
    for (int k = 1; k <= 5; ++k) EXPECT_NEAR(r[k], std::sqrt(r[0]), 1e-12) << header;
    for (int k = 7; k <= 10; ++k) EXPECT_GT(r[k - 1], r[k]) << "g/g0 = " << r[0];
  }
  fs::remove_all(dir);
}

TEST(FiguresCli, BadOnlyIsRefusedBeforeAnythingRuns) {
  const fs::path dir = fs::temp_directory_path() / "dosekit_test_figures_bad";
  fs::remove_all(dir);
  const auto p = run_dosekit("figures --out " + dir.string() + " --only fig7,fig8");
  EXPECT_EQ(p.exit_code, 2);
  EXPECT_TRUE(p.out.empty());
  EXPECT_NE(p.err.find("--only: no figure named 'fig8'"), std::string::npos) << p.err;
  EXPECT_FALSE(fs::exists(dir));
}
