// `dosekit dem run` end to end: the JSON contract, output files, and refused input (exit 2,
// one line on stderr naming the option, nothing on stdout).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>

#include "support/run_process.hpp"

using dosekit::test::run_dosekit;

namespace {

const char* kSmall =
    "dem run --scenario silo --width 0.008 --orifice 0.004 --particles 150 --stiffness 200 "
    "--settle-t-max 0.1 --t-max 0.03 --seed 5";

void expect_usage_error(const std::string& args, const std::string& option) {
  const auto r = run_dosekit(args);
  EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
  EXPECT_TRUE(r.out.empty()) << args << " printed: " << r.out;
  EXPECT_NE(r.err.find(option), std::string::npos) << args << " -> " << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
}

}  // namespace

TEST(CliDemRun, JsonHoldsTheContractFieldsAndOutWritesCsvSidecarAndBed) {
  const std::string dir = std::string(DOSEKIT_BINARY_DIR) + "/dem_cli_out";
  std::filesystem::remove_all(dir);
  const auto r = run_dosekit(std::string(kSmall) + " --out " + dir + " --vtk-every 5000 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k :
       {"particles", "porosity", "mass_rate_kg_s", "mass_rate_ci95_kg_s", "t_empty_s", "jammed",
        "dt_s", "steps", "wall_s", "particle_steps_per_s", "coarse_graining"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  EXPECT_EQ(j["particles"], 150);
  EXPECT_GT(j["steps"].get<double>(), 0);
  // Which kernel ran the contact law (the speed depends on it, the results do not).
  const std::string kernel = j["contact_kernel"].get<std::string>();
  EXPECT_TRUE(kernel == "linear-sse2" || kernel == "linear-avx2" || kernel == "linear-avx512")
      << kernel;
  EXPECT_NE(j["coarse_graining"].get<std::string>().find("200 N/m"), std::string::npos);
  std::ifstream csv(dir + "/discharge.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "t_s,mass_kg");
  const auto side = nlohmann::json::parse(std::ifstream(dir + "/case.json"));
  EXPECT_EQ(side["config"]["particles"], 150);
  EXPECT_EQ(side["config"]["stiffness_n_m"], 200.0);
  EXPECT_EQ(side["seed"], 5);
  EXPECT_TRUE(side.contains("dosekit_version"));
  EXPECT_EQ(side["result"]["steps"], j["steps"]);
  std::ifstream bed(dir + "/bed.csv");
  std::getline(bed, header);
  EXPECT_EQ(header, "x_m,y_m,z_m,d_m");
  EXPECT_FALSE(std::filesystem::is_empty(dir + "/vtk"));
}

TEST(CliDemRun, BadInputExitsTwoNamingTheOption) {
  expect_usage_error("dem run --dt 1 --json", "--dt");
  expect_usage_error("dem run --dt 1 --json", "limit");
  expect_usage_error("dem run --scenario hourglass --json", "--scenario");
  expect_usage_error("dem run --particles -5 --json", "--particles");
  expect_usage_error("dem run --friction abc --json", "--friction");
  expect_usage_error("dem run --bogus 1 --json", "--bogus");
  expect_usage_error("dem run --restitution 1.5 --json", "--restitution");
  expect_usage_error("dem run --orifice 0.05 --json", "--width");
  expect_usage_error("dem run --config /nonexistent/case.toml --json", "--config");
  expect_usage_error("dem run --resume /nonexistent --json", "--resume");
  // Cohesion: the removed constant pull-off says what replaces it; bad combinations are named.
  expect_usage_error("dem run --cohesion 1e-6 --json", "--cohesion-model");
  expect_usage_error("dem run --cohesion-model glue --json", "--cohesion-model");
  expect_usage_error("dem run --bond 2 --json", "--bond");
  expect_usage_error("dem run --cohesion-model vdw --bond 2 --json", "--cutoff");
  expect_usage_error("dem run --cohesion-model vdw --bond 2 --hamaker 1e-19 --cutoff 1e-5 --json",
                     "--bond");
  expect_usage_error("dem run --cohesion-model sjkr --bond 2 --json", "hertz");
  expect_usage_error("dem run --cohesion-energy-density 1e4 --json", "sjkr");
  // The constant head: inside the container (fig8: 26 mm), with enough grains to reach it.
  expect_usage_error("dem run --head 0.03 --json", "--head");
  expect_usage_error("dem run --head 0.03 --json", "container");
  expect_usage_error("dem run --head 0.02 --particles 5000 --json", "needs at least");
  expect_usage_error("dem run --packing tamped --json", "--packing");
  expect_usage_error("dem run --packing dense --fill-friction -1 --json", "--fill-friction");
}

TEST(CliDemRun, JsonReportsTheBondNumberAtTheCasesGravityAndNullWithoutCohesion) {
  // --bond 2 sets two mean grains' pull-off to twice a mean grain's lunar weight: at g = 3.24
  // the case's Bo is 1.
  const auto r = run_dosekit(std::string(kSmall) +
                             " --cohesion-model vdw --bond 2 --cutoff 1e-5 --g 3.24 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["bond_number"].get<double>(), 1.0, 1e-9);
  EXPECT_EQ(j["cohesion_model"], "vdw");
  EXPECT_EQ(j["contact_kernel"], "generic");
  const double m = 2900.0 * 3.14159265358979 / 6.0 * 1e-9;  // mean grain (1 mm)
  EXPECT_NEAR(j["pull_off_n"].get<double>() / (2.0 * m * 1.62), 1.0, 1e-9);
  const auto dry = run_dosekit(std::string(kSmall) + " --json");
  ASSERT_EQ(dry.exit_code, 0) << dry.err;
  EXPECT_TRUE(nlohmann::json::parse(dry.out)["bond_number"].is_null());
}
