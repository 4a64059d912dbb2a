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

#include "dosekit/cli/figures.hpp"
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

// Fig. 11's arch: read back a frame in dem::write_vtk's format and find what holds the outlet.
TEST(FiguresCli, TheOutletArchIsTheLowestStaticLayerOverTheOutlet) {
  namespace fs = std::filesystem;
  const fs::path vtk = fs::temp_directory_path() / "dosekit_fig11_arch_frame.vtk";
  // Over a 5 mm outlet: a plug of 1 mm grains resting at the outlet plane (centres at 0.5 mm),
  // a second layer at 1.3 mm, one grain higher up (2.6 mm); beside it two grains on the
  // walls; one grain below the plane (already leaving) that is no part of it.
  struct G {
    double x, y, z, r, vz;
  };
  const std::vector<G> grains = {
      {-1.5e-3, 0, 0.5e-3, 0.5e-3, 0},    {0, 0, 0.5e-3, 0.5e-3, 0},
      {1.5e-3, 0, 0.52e-3, 0.5e-3, 1e-6}, {0, 1e-3, 1.3e-3, 0.5e-3, 0},
      {0, 0, 2.6e-3, 0.5e-3, 0},          {4e-3, 0, 0.2e-3, 0.5e-3, 0},
      {-4e-3, 3e-3, 0.6e-3, 0.5e-3, 0},   {1e-3, 1e-3, -1e-3, 0.5e-3, -0.3}};
  {
    std::ofstream f(vtk);
    f << "# vtk DataFile Version 3.0\ndosekit dem grains\nASCII\nDATASET POLYDATA\nPOINTS "
      << grains.size() << " double\n";
    for (const G& g : grains) f << g.x << " " << g.y << " " << g.z << "\n";
    f << "VERTICES " << grains.size() << " " << 2 * grains.size() << "\n";
    for (std::size_t k = 0; k < grains.size(); ++k) f << "1 " << k << "\n";
    f << "POINT_DATA " << grains.size() << "\nSCALARS radius double 1\nLOOKUP_TABLE default\n";
    for (const G& g : grains) f << g.r << "\n";
    f << "SCALARS id unsigned_int 1\nLOOKUP_TABLE default\n";
    for (std::size_t k = 0; k < grains.size(); ++k) f << k << "\n";
    f << "VECTORS velocity double\n";
    for (const G& g : grains) f << "0 0 " << g.vz << "\n";
  }
  const auto frame = dosekit::cli::read_vtk_frame(vtk.string());
  ASSERT_EQ(frame.size(), grains.size());
  EXPECT_DOUBLE_EQ(frame[7].speed, 0.3);
  const auto arch = dosekit::cli::find_outlet_arch(frame, 5e-3, 1e-3);
  EXPECT_EQ(arch.grains, 4U);  // the plug's three and the layer above them, not 2.6 mm
  EXPECT_DOUBLE_EQ(arch.z_centre_m, 0.5e-3);
  EXPECT_DOUBLE_EQ(arch.z_top_m, 1.3e-3);
  EXPECT_NEAR(arch.z_bottom_m, 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(arch.speed_max_m_s, 1e-6);
  // Nothing over the outlet: no arch.
  EXPECT_EQ(dosekit::cli::find_outlet_arch({{4e-3, 0, 0.5e-3, 0.5e-3, 0}}, 5e-3, 1e-3).grains, 0U);
  // A file that is not a frame is an error naming it.
  std::ofstream(vtk) << "not a frame\n";
  EXPECT_THROW((void)dosekit::cli::read_vtk_frame(vtk.string()), std::runtime_error);
  fs::remove(vtk);
}
