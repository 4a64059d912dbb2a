// The LIGGGHTS backend (liggghts_backend.hpp): the deck, bed and meshes it writes from a
// CaseConfig, what it refuses, the CLI's exit 2 for a missing engine, and (when `liggghts` and
// `mpirun` are installed; skipped otherwise) one small silo run by both engines from the same
// bed, read back into the same result.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include "dosekit/dem/case/liggghts_backend.hpp"
#include "dosekit/dem/case/run.hpp"
#include "dosekit/dem/engine/contact/normal_linear.hpp"
#include "support/run_process.hpp"

namespace dem = dosekit::dem;
using dosekit::test::run_dosekit;
using dosekit::test::run_process;

namespace {

dem::CaseConfig lig(const std::string& scenario) {
  dem::CaseConfig c = dem::default_case(scenario);
  c.engine = "liggghts";
  c.particles = 200;
  return c;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

// The line of `deck` that starts with `head`, or "" if none.
std::string line_of(const std::string& deck, const std::string& head) {
  std::istringstream in(deck);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(head, 0) == 0) return line;
  }
  return {};
}

std::string refusal_field(const dem::CaseConfig& c) {
  try {
    (void)dem::liggghts_inputs(c);
  } catch (const dem::ConfigError& e) {
    return e.field();
  }
  return "(accepted)";
}

bool liggghts_installed() {
  return run_process("command -v liggghts && command -v mpirun").exit_code == 0;
}

}  // namespace

TEST(LiggghtsBackend, RefusesWhatTheDeckCannotExpressNamingTheField) {
  dem::CaseConfig c = lig("silo");
  c.cohesion_model = dem::CohesionModel::vdw;
  c.hamaker_j = 1e-19;
  c.vdw_cutoff_m = 1e-5;
  EXPECT_EQ(refusal_field(c), "cohesion_model");
  EXPECT_EQ(refusal_field(lig("slot")), "scenario");
  c = lig("silo");
  c.threads = 2;
  EXPECT_EQ(refusal_field(c), "threads");
  c = lig("silo");
  c.checkpoint_every = 100;
  c.out_dir = "/tmp";
  EXPECT_EQ(refusal_field(c), "checkpoint_every");
  EXPECT_EQ(refusal_field(lig("silo")), "(accepted)");
  // A distributed engine takes more grains than one process holds.
  c = lig("silo");
  c.particles = 25000000;
  EXPECT_NO_THROW(dem::validate(c));
  c.engine = "native";
  EXPECT_THROW(dem::validate(c), dem::ConfigError);
}

TEST(LiggghtsBackend, LinearLawGetsTheNativeDashpotForMeanGrainsAndPerTypeFriction) {
  dem::CaseConfig c = lig("fig8");
  c.wall_friction = 0.3;
  c.restitution = 0.5;
  const dem::LiggghtsInputs in = dem::liggghts_inputs(c);
  const std::string& deck = in.text("in.case");
  EXPECT_EQ(line_of(deck, "pair_style"),
            "pair_style gran model hooke/stiffness tangential history");
  EXPECT_EQ(line_of(deck, "fix m5"),
            "fix m5 all property/global coefficientFriction peratomtypepair 2 0.6 0.3 0.3 0.3");
  // gamman m* = 2 beta sqrt(kn m*): gamman = 2 beta sqrt(kn / m*), m* = m/2 between two mean
  // grains, m* = m against a wall.
  const double m = dem::mean_grain_mass_kg(c);
  const double beta = dem::damping_ratio_from_restitution(0.5);
  std::istringstream g(
      line_of(deck, "fix m3")
          .substr(std::string("fix m3 all property/global gamman peratomtypepair 2 ").size()));
  double g11 = 0, g12 = 0;
  g >> g11 >> g12;
  EXPECT_NEAR(g11, 2.0 * beta * std::sqrt(1e4 / (0.5 * m)), 1e-9 * g11);
  EXPECT_NEAR(g12, 2.0 * beta * std::sqrt(1e4 / m), 1e-9 * g12);
  EXPECT_EQ(in.grains, 200U);
  EXPECT_EQ(count(in.text("bed.data"), " 1 ") >= 200, true);
  EXPECT_EQ(std::stod(line_of(deck, "timestep").substr(9)), in.dt_s);
}

TEST(LiggghtsBackend, HertzRollingAndSjkrMapToLiggghtsModelsWithTheBondStrength) {
  dem::CaseConfig c = lig("silo");
  c.contact = dem::ContactLaw::hertz;
  c.rolling_friction = 0.1;
  c.cohesion_model = dem::CohesionModel::sjkr;
  c.bond_lunar = 5.0;
  const std::string deck = dem::liggghts_inputs(c).text("in.case");
  EXPECT_EQ(line_of(deck, "pair_style"),
            "pair_style gran model hertz tangential history cohesion sjkr rolling_friction epsd2");
  EXPECT_NE(line_of(deck,
                    "fix walls all wall/gran model hertz tangential history "
                    "cohesion sjkr rolling_friction epsd2"),
            "");
  const double kc = dem::case_contact_law(c, c.friction).cohesion.energy_density_j_m3;
  ASSERT_GT(kc, 0.0);
  std::array<char, 32> buf{};
  const std::string kc_text(buf.data(), std::to_chars(buf.data(), buf.data() + 32, kc).ptr);
  EXPECT_EQ(line_of(deck, "fix m7"),
            "fix m7 all property/global cohesionEnergyDensity peratomtypepair 2 " + kc_text + " " +
                kc_text + " " + kc_text + " " + kc_text);
  EXPECT_NE(line_of(deck, "fix m1 all property/global youngsModulus peratomtype 5e+06 5e+06"), "");
  EXPECT_NE(line_of(deck, "fix m6 all property/global coefficientRollingFriction"), "");
}

TEST(LiggghtsBackend, MeshesAreTheScenarioWallsAndTheGateIsItsOwnMesh) {
  // fig8: two frustum stages (8 quads) and four box sides (4 quads), 2 triangles each.
  const dem::LiggghtsInputs f = dem::liggghts_inputs(lig("fig8"));
  EXPECT_EQ(count(f.text("walls.stl"), "facet normal"), 24U);
  EXPECT_EQ(count(f.text("gate.stl"), "facet normal"), 2U);
  // silo: the floor around the hole (4 quads) and four sides; the gate shuts the hole.
  const dem::LiggghtsInputs s = dem::liggghts_inputs(lig("silo"));
  EXPECT_EQ(count(s.text("walls.stl"), "facet normal"), 16U);
  EXPECT_EQ(count(s.text("gate.stl"), "facet normal"), 2U);
  const std::string deck = s.text("in.case");
  EXPECT_NE(deck.find("meshes walls_mesh gate_mesh"), std::string::npos);
  // At the opening the gate mesh leaves the wall fix.
  EXPECT_LT(deck.find("label settled"), deck.find("unfix gate_mesh"));
  EXPECT_NE(deck.find("fix grav all gravity 9.80665 vector 0 0 -1"), std::string::npos);
}

TEST(LiggghtsBackend, GravityProfileBecomesTimeVaryingFixGravityAfterTheOpening) {
  const std::string csv =
      (std::filesystem::temp_directory_path() / "dosekit_lig_profile.csv").string();
  std::ofstream(csv) << "t_s,g_m_s2\n0,9.8\n0.5,1.62\n1.0,1.62\n";
  dem::CaseConfig c = lig("silo");
  c.g_profile_csv = csv;
  const std::string deck = dem::liggghts_inputs(c).text("in.case");
  // Settling under g(0), then g(t) from t = 0 at the opening: one ramp piece (the last piece
  // is flat and needs no term).
  EXPECT_NE(deck.find("fix grav all gravity 9.8 vector 0 0 -1\n"), std::string::npos);
  EXPECT_NE(deck.find("variable gz_0 equal 16.36*((v_tg>0)*(v_tg<0.5)*(v_tg-0)+(v_tg>=0.5)*0.5)"),
            std::string::npos)
      << deck;
  EXPECT_EQ(deck.find("variable gz_1 "), std::string::npos);
  EXPECT_NE(deck.find("fix grav all gravity v_gm vector 0 0 v_gdz"), std::string::npos);
  EXPECT_LT(deck.find("label settled"), deck.find("unfix grav"));
  std::filesystem::remove(csv);
}

TEST(LiggghtsBackend, ConstantHeadIsAnInsertPackLayerAtTheBedTopAndItsMassIsCounted) {
  dem::CaseConfig c = lig("silo");
  c.width_m = 0.012;
  c.orifice_m = 0.004;
  c.particles = 0;  // the fill the head needs
  c.head_m = 0.01;
  const dem::LiggghtsInputs in = dem::liggghts_inputs(c);
  EXPECT_EQ(static_cast<std::int64_t>(in.grains), dem::head_fill_grains(c));
  const std::string deck = in.text("in.case");
  // After the opening, a block from head - d_max/2 to d_max above the settled top, held at its
  // count of the opening, refilled at rest without overlaps.
  const std::string ins = line_of(deck, "fix ins all insert/pack");
  ASSERT_FALSE(ins.empty()) << deck;
  for (const char* part :
       {"particles_in_region ${head_n0}", "region head_layer", "overlapcheck yes", "all_in yes",
        "vel constant 0 0 0", "distributiontemplate head_pdd"}) {
    EXPECT_NE(ins.find(part), std::string::npos) << part << " in " << ins;
  }
  EXPECT_LT(deck.find("label settled"), deck.find("fix ins all insert/pack"));
  EXPECT_LT(deck.find("variable head_n0 equal ${head_n}"), deck.find("fix ins all insert/pack"));
  const double d_min = 2.0 * c.diameter_m / (1.0 + c.size_ratio), d_max = c.size_ratio * d_min;
  std::istringstream region(line_of(deck, "region head_layer block"));
  std::string w1, w2, w3;
  std::array<double, 5> box{};
  region >> w1 >> w2 >> w3 >> box[0] >> box[1] >> box[2] >> box[3] >> box[4];
  EXPECT_NEAR(box[0], -0.5 * c.width_m, 1e-5);
  EXPECT_NEAR(box[1], 0.5 * c.width_m, 1e-5);
  EXPECT_NEAR(box[4], c.head_m - 0.5 * d_max, 1e-12);
  // The size classes: radii inside the bed's range, number shares summing to 1.
  std::istringstream dist(
      line_of(deck, "fix head_pdd all particledistribution/discrete/numberbased"));
  std::string word;
  int classes = 0;
  dist >> word >> word >> word >> word >> word >> classes;
  double share_sum = 0.0;
  for (int k = 0; k < classes; ++k) {
    std::string id;
    double share = 0;
    dist >> id >> share;
    share_sum += share;
    const std::string tmpl = line_of(deck, "fix " + id + " all particletemplate/sphere");
    const double r = std::stod(tmpl.substr(tmpl.find("radius constant ") + 16));
    EXPECT_GE(r, 0.5 * d_min * (1 - 1e-9));
    EXPECT_LE(r, 0.5 * d_max * (1 + 1e-9));
  }
  EXPECT_GE(classes, 2);
  EXPECT_NEAR(share_sum, 1.0, 1e-9);
  // Discharged = m0 + mass put back - mass in the box.
  EXPECT_NE(deck.find("variable mins equal f_ins[2]"), std::string::npos);
  EXPECT_NE(deck.find("variable mout equal ${m0}+v_mins-mass(all)"), std::string::npos);
  // Without a head nothing is put back.
  const std::string plain = dem::liggghts_inputs(lig("silo")).text("in.case");
  EXPECT_EQ(plain.find("insert/pack"), std::string::npos);
  EXPECT_NE(plain.find("variable mins equal 0"), std::string::npos);
  // fig8: the block spans the straight box, so the head must reach it.
  dem::CaseConfig f = lig("fig8");
  f.particles = 0;
  f.head_m = 1.5 * f.stage_height_m;
  try {
    dem::validate(f);
    ADD_FAILURE() << "a fig8 head below the straight box was accepted";
  } catch (const dem::ConfigError& e) {
    EXPECT_EQ(e.field(), "head_m");
    EXPECT_NE(std::string(e.what()).find("straight box"), std::string::npos) << e.what();
  }
  f.engine = "native";
  EXPECT_NO_THROW(dem::validate(f));
}

TEST(LiggghtsBackend, MissingEngineOrLauncherIsAConfigErrorSayingWhatToInstall) {
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  const std::string empty = (std::filesystem::temp_directory_path() / "dosekit_no_bin").string();
  std::filesystem::create_directories(empty);
  setenv("PATH", empty.c_str(), 1);
  dem::CaseConfig c = lig("silo");
  try {
    dem::check_liggghts_installed(c);
    ADD_FAILURE() << "accepted without liggghts";
  } catch (const dem::ConfigError& e) {
    EXPECT_EQ(e.field(), "engine");
    EXPECT_NE(std::string(e.what()).find("apt-get install liggghts"), std::string::npos);
  }
  // A liggghts but no launcher.
  const std::string fake = empty + "/liggghts";
  std::ofstream(fake) << "#!/bin/sh\n";
  std::filesystem::permissions(fake, std::filesystem::perms::owner_all);
  c.mpirun = "no-such-launcher --flag";
  try {
    dem::check_liggghts_installed(c);
    ADD_FAILURE() << "accepted without a launcher";
  } catch (const dem::ConfigError& e) {
    EXPECT_EQ(e.field(), "mpirun");
    EXPECT_NE(std::string(e.what()).find("no-such-launcher"), std::string::npos);
  }
  setenv("PATH", saved.c_str(), 1);
  std::filesystem::remove_all(empty);
}

TEST(LiggghtsBackend, CliRefusalsExitTwoNamingTheOption) {
  const char* base =
      "dem run --scenario silo --engine liggghts --particles 50 --width 0.008 "
      "--orifice 0.004";
  auto one_line_naming = [](const dosekit::test::ProcessResult& r, const std::string& opt) {
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_NE(r.err.find(opt), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  };
  one_line_naming(
      run_dosekit(std::string(base) + " --cohesion-model vdw --hamaker 1e-19 --cutoff 1e-5 --json"),
      "--cohesion-model");
  one_line_naming(run_dosekit(std::string(base) + " --threads 2 --json"), "--threads");
  one_line_naming(run_dosekit(std::string(base) + " --engine gpu --json"), "--engine");
  one_line_naming(run_dosekit("dem run --scenario silo --ranks 2 --json"), "--ranks");
  // No liggghts on PATH (the shell and the launcher stay reachable by absolute path).
  const std::string empty = (std::filesystem::temp_directory_path() / "dosekit_no_bin2").string();
  std::filesystem::create_directories(empty);
  one_line_naming(
      run_process("PATH=" + empty + " " + std::string(DOSEKIT_EXE) + " " + base + " --json"),
      "apt-get install liggghts");
  std::filesystem::remove_all(empty);
}

// Both engines from the same settled bed: the same JSON keys and files, and the mean rate over
// the same discharged-mass interval within 10 % (a 150-grain silo; docs/validation.md has the
// study at the acceptance's sizes).
TEST(LiggghtsBackend, SmallSiloRunsOnBothEnginesFromOneBedWithMatchingRates) {
  if (!liggghts_installed()) {
    GTEST_SKIP() << "liggghts or mpirun not installed (apt-get install liggghts): skipped";
  }
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(DOSEKIT_BINARY_DIR) / "dem_liggghts_small";
  fs::remove_all(dir);
  const std::string common =
      "dem run --scenario silo --width 0.008 --orifice 0.004 --stiffness 200 --seed 5 ";
  const auto lr = run_dosekit(common + "--particles 150 --settle-t-max 0.1 --t-max 0.15 " +
                              "--engine liggghts --out " + (dir / "lig").string() + " --json");
  ASSERT_EQ(lr.exit_code, 0) << lr.err;
  const auto nr = run_dosekit(common + "--init " + (dir / "lig" / "bed.csv").string() +
                              " --settle-t-max 0.1 --t-max 0.15 --out " +
                              (dir / "native").string() + " --json");
  ASSERT_EQ(nr.exit_code, 0) << nr.err;
  const auto l = nlohmann::json::parse(lr.out), n = nlohmann::json::parse(nr.out);
  for (const auto& item : n.items()) EXPECT_TRUE(l.contains(item.key())) << item.key();
  EXPECT_EQ(l["engine"], "liggghts");
  EXPECT_EQ(l["ranks"], 1);
  EXPECT_EQ(n["engine"], "native");
  EXPECT_EQ(l["particles"], n["particles"]);
  const auto side = nlohmann::json::parse(std::ifstream(dir / "lig" / "case.json"));
  EXPECT_NE(side["liggghts_deck"].get<std::string>().find("pair_style gran"), std::string::npos);
  EXPECT_NE(side["liggghts_log"].get<std::string>().find("Loop time"), std::string::npos);
  EXPECT_EQ(side["result"]["engine"], "liggghts");
  // Mean rate between 10 % and 40 % of the bed's mass, read from each discharge.csv.
  auto mean_rate = [](const fs::path& csv, double m_lo, double m_hi) {
    std::ifstream f(csv);
    std::string line;
    std::getline(f, line);
    double t_lo = NAN, t_hi = NAN;
    while (std::getline(f, line)) {
      double t = 0, m = 0;
      if (std::sscanf(line.c_str(), "%lf,%lf", &t, &m) != 2) continue;
      if (std::isnan(t_lo) && m >= m_lo) t_lo = t;
      if (std::isnan(t_hi) && m >= m_hi) t_hi = t;
    }
    return (m_hi - m_lo) / (t_hi - t_lo);
  };
  const double m0 = n["mass_initial_kg"].get<double>();
  ASSERT_GT(n["mass_discharged_kg"].get<double>(), 0.4 * m0);
  ASSERT_GT(l["mass_discharged_kg"].get<double>(), 0.4 * m0);
  const double wl = mean_rate(dir / "lig" / "discharge.csv", 0.1 * m0, 0.4 * m0);
  const double wn = mean_rate(dir / "native" / "discharge.csv", 0.1 * m0, 0.4 * m0);
  std::printf("small silo, mean rate 10-40 %% of the bed: liggghts %.6g kg/s, native %.6g kg/s\n",
              wl, wn);
  EXPECT_NEAR(wl / wn, 1.0, 0.10) << "liggghts " << wl << " kg/s, native " << wn << " kg/s";
}

// `dem sweep --engine liggghts`: the cases go into the same store, their key holds the engine
// but not the ranks, so a rerun on other ranks resumes (skips) instead of running again.
TEST(LiggghtsBackend, ConstantHeadPutsBackWhatLeavesOnTheLiggghtsEngine) {
  if (!liggghts_installed()) {
    GTEST_SKIP() << "liggghts or mpirun not installed (apt-get install liggghts): skipped";
  }
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(DOSEKIT_BINARY_DIR) / "dem_liggghts_head";
  fs::remove_all(dir);
  constexpr double kHead = 0.006;
  const auto lr = run_dosekit(
      "dem run --scenario silo --width 0.01 --orifice 0.005 --stiffness 200 --seed 5 "
      "--head 0.006 --settle-t-max 0.1 --t-max 0.4 --engine liggghts --out " +
      dir.string() + " --json");
  ASSERT_EQ(lr.exit_code, 0) << lr.err;
  const auto l = nlohmann::json::parse(lr.out);
  EXPECT_EQ(l["head_m"], kHead);
  EXPECT_EQ(l["stop_reason"], "t_max");
  // Grain centres above the head in a LIGGGHTS dump (id radius x y z).
  auto above_head = [&](const char* name) {
    std::ifstream f(dir / "liggghts" / name);
    std::string line;
    while (std::getline(f, line) && line.rfind("ITEM: ATOMS", 0) != 0) {
    }
    std::size_t n = 0;
    double id = 0, r = 0, x = 0, y = 0, z = 0;
    while (f >> id >> r >> x >> y >> z) n += z > kHead ? 1U : 0U;
    return n;
  };
  const std::size_t at_open = above_head("open.dump"), at_end = above_head("final.dump");
  const double grain = l["mass_initial_kg"].get<double>() / l["particles"].get<double>();
  const double out = l["mass_discharged_kg"].get<double>() / grain;  // in mean grains
  const auto back = static_cast<double>(l["reinserted"].get<std::uint64_t>());
  std::printf("liggghts head: %.0f grains out, %.0f put back; above the head %zu -> %zu\n", out,
              back, at_open, at_end);
  // More left than stood above the head: without the layer the bed would be below it.
  ASSERT_GT(out, static_cast<double>(at_open));
  EXPECT_GE(static_cast<double>(at_end), 0.9 * static_cast<double>(at_open));
  EXPECT_NEAR(back / out, 1.0, 0.1);
}

TEST(LiggghtsBackend, SweepStoresLiggghtsCasesAndResumesOnOtherRanks) {
  if (!liggghts_installed()) {
    GTEST_SKIP() << "liggghts or mpirun not installed (apt-get install liggghts): skipped";
  }
  const std::string db = std::string(DOSEKIT_BINARY_DIR) + "/dem_liggghts_sweep.sqlite";
  std::filesystem::remove(db);
  const std::string args =
      "dem sweep --scenario silo --width 0.008 --orifice 0.004 --particles 100 --stiffness 200 "
      "--settle-t-max 0.05 --t-max 0.05 --engine liggghts --g 9.8 --seeds 1 --db " +
      db + " --json";
  const auto first = run_dosekit(args + " --ranks 2");
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const auto j1 = nlohmann::json::parse(first.out);
  EXPECT_EQ(j1["cases_run"], 1);
  EXPECT_EQ(j1["table"][0]["runs"], 1);
  // 100 grains drain without a steady window: the table takes only steady rates.
  EXPECT_TRUE(j1["table"][0]["mass_rate_kg_s"].is_null()) << j1["table"][0];
  const auto again = run_dosekit(args);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const auto j2 = nlohmann::json::parse(again.out);
  EXPECT_EQ(j2["cases_run"], 0);
  EXPECT_EQ(j2["cases_skipped"], 1);
  // An unknown engine is refused naming the option.
  const auto r = run_dosekit(
      "dem sweep --scenario silo --width 0.008 --orifice 0.004 --particles 100 --stiffness 200 "
      "--settle-t-max 0.05 --t-max 0.05 --g 9.8 --seeds 1 --db " +
      db + " --json --engine gpu");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--engine"), std::string::npos) << r.err;
  std::filesystem::remove(db);
}
