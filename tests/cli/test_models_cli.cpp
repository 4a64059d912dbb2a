// The model commands' contract: `dosekit kirya|dla|beverloo|dose|demo --json` print one JSON
// object whose numbers equal flightlib's (17 significant digits, so exactly), the worked examples
// of docs/models.md, and bad input gives exit 2 with one line on stderr naming the option.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "dosekit/flight/beverloo.hpp"
#include "dosekit/flight/dla.hpp"
#include "dosekit/flight/dose_time.hpp"
#include "dosekit/flight/kirya.hpp"
#include "support/run_process.hpp"

using dosekit::test::run_dosekit;
using nlohmann::json;
namespace fl = dosekit::flight;

namespace {
json run_json(const std::string& args) {
  const auto r = run_dosekit(args + " --json");
  EXPECT_EQ(r.exit_code, 0) << args << "\n" << r.err;
  EXPECT_EQ(r.err, "") << args;
  return json::parse(r.out);
}

/// Exit 2, nothing on stdout, exactly one line on stderr that contains `needle`.
void expect_usage_error(const std::string& args, const std::string& needle) {
  const auto r = run_dosekit(args);
  EXPECT_EQ(r.exit_code, 2) << args;
  EXPECT_EQ(r.out, "") << args;
  EXPECT_NE(r.err.find(needle), std::string::npos) << args << " -> " << r.err;
  ASSERT_FALSE(r.err.empty()) << args;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << args << " -> " << r.err;
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = std::string(DOSEKIT_BINARY_DIR) + "/" + name;
  std::ofstream(path) << text;
  return path;
}
}  // namespace

TEST(ModelsCli, KiryaPrintsFlightlibValuesExactly) {
  const json j = run_json("kirya --g 3.71 --mu 0.6 --a 0.01 --d 0.001 --length 0.01");
  fl::KiryaParams<double> p;
  p.g_m_s2 = 3.71, p.mu = 0.6, p.a_m = 0.01, p.d_m = 0.001;
  const auto f = *fl::kirya_flow(p);
  EXPECT_EQ(j["Q_m2_s"].get<double>(), f.Q_m2_s);
  EXPECT_EQ(j["K1"].get<double>(), f.K1);
  EXPECT_EQ(j["chi"].get<double>(), f.chi);
  EXPECT_EQ(j["zeta"].get<double>(), f.zeta);
  EXPECT_EQ(j["h_c_m"].get<double>(), f.h_c_m);
  const auto o = *fl::kirya_orifice_rate(p, 0.01, fl::Material<double>{});
  EXPECT_EQ(j["volume_rate_m3_s"].get<double>(), o.volume_rate_m3_s);
  EXPECT_EQ(j["mass_rate_kg_s"].get<double>(), o.mass_rate_kg_s);
  // Worked example of docs/models.md: Mars, 10 mm slit, 1 mm grains.
  EXPECT_NEAR(j["Q_m2_s"].get<double>(), 1.59684776e-3, 1e-11);
  EXPECT_NEAR(j["mass_rate_kg_s"].get<double>(), 0.0296374945, 1e-10);
  const json no_length = run_json("kirya --g 3.71 --mu 0.6 --a 0.01 --d 0.001");
  EXPECT_FALSE(no_length.contains("mass_rate_kg_s"));
  EXPECT_TRUE(no_length.contains("Q_m2_s"));
}

TEST(ModelsCli, DlaPrintsEmptyingTimeAndStateOrItsStatus) {
  const json j = run_json("dla --xi 0.3 --Q 0.003 --a 0.1 --alpha 1.0471975511965976 --t 10");
  const auto c =
      *fl::dla_configure(fl::DlaParams<double>{0.3, 0.003, 0.1, 1.0471975511965976, 0.001});
  const auto s = *fl::dla_state(c, 10.0);
  EXPECT_EQ(j["T_empty_s"].get<double>(), *fl::dla_empty_time(c));
  EXPECT_NEAR(j["T_empty_s"].get<double>(), 27.3195974, 1e-6);  // docs/models.md: paper's case 2
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["y_m"].get<double>(), s.y_m);
  EXPECT_EQ(j["v_m_s"].get<double>(), s.v_m_s);
  EXPECT_EQ(j["h1_m"].get<double>(), s.h1_m);
  const json gone = run_json("dla --xi 0.3 --Q 0.003 --a 0.1 --alpha 1.0471975511965976 --t 30");
  EXPECT_EQ(gone["status"], "layer_exited");
  EXPECT_FALSE(gone.contains("y_m"));
  EXPECT_FALSE(run_json("dla --xi 0.3 --Q 0.003 --a 0.1 --alpha 1.0").contains("status"));
}

TEST(ModelsCli, BeverlooShapesMatchFlightlib) {
  for (const std::string shape : {"circle", "square", "slot"}) {
    const std::string extra = shape == "slot" ? " --length 0.05" : "";
    const json j = run_json("beverloo --g 1.62 --D 0.01 --d 0.001 --shape " + shape + extra);
    fl::BeverlooParams<double> p;
    p.g_m_s2 = 1.62, p.D_m = 0.01, p.d_m = 0.001;
    p.shape = shape == "circle"
                  ? fl::OrificeShape::circle
                  : (shape == "square" ? fl::OrificeShape::square : fl::OrificeShape::slot);
    p.length_m = shape == "slot" ? 0.05 : 0.0;
    EXPECT_EQ(j["mass_rate_kg_s"].get<double>(), *fl::beverloo_mass_rate(p, fl::Material<double>{}))
        << shape;
  }
  // docs/models.md worked example: 10 mm square orifice on the Moon.
  EXPECT_NEAR(run_json("beverloo --g 1.62 --D 0.01 --d 0.001 --shape square")["mass_rate_kg_s"]
                  .get<double>(),
              0.0116203954, 1e-10);
  // C, k, density and porosity are honoured: W is linear in C and in rho (1 - porosity).
  const double w = run_json("beverloo --g 9.81 --D 0.02 --d 0.001")["mass_rate_kg_s"];
  const double w2 =
      run_json("beverloo --g 9.81 --D 0.02 --d 0.001 --C 1.16 --density 1450 --porosity 0.36")
          ["mass_rate_kg_s"];
  EXPECT_NEAR(w2 / w, 1.0, 1e-15);
}

TEST(ModelsCli, DoseUnderConstantGravityIsMassOverRate) {
  const json j = run_json("dose --mass 0.05 --g 3.71 --mu 0.6 --a 0.01 --d 0.001");
  EXPECT_EQ(j["status"], "ok");
  EXPECT_NEAR(j["t_done_s"].get<double>(), 0.05 / j["mass_rate_ref_kg_s"].get<double>(), 1e-14);
  EXPECT_NEAR(j["t_done_s"].get<double>(), 1.68705219, 1e-8);  // docs/models.md
  const json b = run_json(
      "dose --mass 0.05 --g 9.81 --model beverloo --D 0.01 --d 0.001 --shape square --t-start 2");
  EXPECT_NEAR(b["t_done_s"].get<double>(), 2 + 0.05 / b["mass_rate_ref_kg_s"].get<double>(), 1e-13);
}

TEST(ModelsCli, DoseFollowsAGravityProfileCsv) {
  const std::string path =
      write_temp("dose_profile_models_cli.csv",
                 "# a parabola: 1 g, 1.8 g, 0.16 g\nt_s,g_m_s2\n0,9.81\n20,17.7\n40,1.57\n");
  const json j = run_json("dose --mass 0.5 --profile-csv " + path + " --mu 0.6 --a 0.01 --d 0.001");
  fl::GravityProfile<double, 4> p;
  ASSERT_EQ(p.push_back(0, 9.81), fl::Status::ok);
  ASSERT_EQ(p.push_back(20, 17.7), fl::Status::ok);
  ASSERT_EQ(p.push_back(40, 1.57), fl::Status::ok);
  fl::KiryaParams<double> k;
  k.g_m_s2 = 9.80665, k.mu = 0.6, k.a_m = 0.01, k.d_m = 0.001;
  const auto rate = *fl::kirya_rate_model(k, 0.01, fl::Material<double>{});
  EXPECT_EQ(j["t_done_s"].get<double>(), *fl::time_to_deliver(p.view(), rate, 0.5, 0.0));
  EXPECT_EQ(j["g_ref_m_s2"].get<double>(), 9.80665);
  // Ends at 0 g before the mass is delivered: a named status, not inf.
  const std::string zero =
      write_temp("dose_profile_zero_models_cli.csv", "t_s,g_m_s2\n0,9.81\n1,0\n");
  const json n = run_json("dose --mass 0.5 --profile-csv " + zero + " --mu 0.6 --a 0.01 --d 0.001");
  EXPECT_EQ(n["status"], "out_of_domain");
  EXPECT_TRUE(n["t_done_s"].is_null());
}

TEST(ModelsCli, BadProfileCsvNamesTheLine) {
  const std::string unsorted =
      write_temp("dose_bad1_models_cli.csv", "t_s,g_m_s2\n0,9.81\n5,3\n4,3\n");
  expect_usage_error("dose --mass 0.1 --profile-csv " + unsorted + " --mu 0.6 --a 0.01 --d 0.001",
                     ":4: t_s must increase");
  const std::string negative = write_temp("dose_bad2_models_cli.csv", "t_s,g_m_s2\n0,9.81\n5,-1\n");
  expect_usage_error("dose --mass 0.1 --profile-csv " + negative + " --mu 0.6 --a 0.01 --d 0.001",
                     ":3: g_m_s2 must be >= 0");
  const std::string text = write_temp("dose_bad3_models_cli.csv", "t_s,g_m_s2\n0,abc\n");
  expect_usage_error("dose --mass 0.1 --profile-csv " + text + " --mu 0.6 --a 0.01 --d 0.001",
                     ":2:");
  const std::string columns = write_temp("dose_bad4_models_cli.csv", "time,g\n0,1\n");
  expect_usage_error("dose --mass 0.1 --profile-csv " + columns + " --mu 0.6 --a 0.01 --d 0.001",
                     "t_s");
}

TEST(ModelsCli, DemoTabulatesEarthMarsMoon) {
  const json j = run_json("demo --models-only");
  ASSERT_EQ(j["bodies"].size(), 3u);
  EXPECT_EQ(j["bodies"][0]["body"], "Earth");
  EXPECT_EQ(j["bodies"][1]["g_m_s2"].get<double>(), 3.71);
  EXPECT_EQ(j["bodies"][2]["body"], "Moon");
  // Rates fall and emptying times rise with gravity, all as sqrt(g).
  const auto& e = j["bodies"][0];
  const auto& m = j["bodies"][2];
  EXPECT_NEAR(m["kirya_mass_rate_kg_s"].get<double>() / e["kirya_mass_rate_kg_s"].get<double>(),
              std::sqrt(1.62 / 9.81), 1e-14);
  EXPECT_NEAR(
      m["beverloo_mass_rate_kg_s"].get<double>() / e["beverloo_mass_rate_kg_s"].get<double>(),
      std::sqrt(1.62 / 9.81), 1e-14);
  EXPECT_NEAR(e["dla_T_empty_s"].get<double>() / m["dla_T_empty_s"].get<double>(),
              std::sqrt(1.62 / 9.81), 1e-14);
  EXPECT_EQ(j["settings"]["density_kg_m3"].get<double>(), 2900);
  const auto text = run_dosekit("demo --models-only");
  EXPECT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("Mars"), std::string::npos);
}

TEST(ModelsCli, BadInputExitsTwoNamingTheOption) {
  expect_usage_error("kirya --mu 0.6 --a 0.01 --d 0.001 --json", "--g");
  expect_usage_error("kirya --g 3.71 --mu 0 --a 0.01 --d 0.001 --json", "--mu must be > 0");
  expect_usage_error("kirya --g 3.71 --mu -1 --a 0.01 --d 0.001 --json", "--mu");
  expect_usage_error("kirya --g 3.71 --mu nan --a 0.01 --d 0.001 --json", "--mu");
  expect_usage_error("kirya --g inf --mu 0.6 --a 0.01 --d 0.001 --json", "--g");
  expect_usage_error("kirya --g 3.71 --mu 0.6 --a 0 --d 0.001 --json", "--a");
  expect_usage_error("kirya --g 0 --mu 0.6 --a 0.01 --d 0.001 --json", "--g");
  expect_usage_error("kirya --g 3.71 --mu 0.6 --a 0.01 --d 0.01 --json",
                     "--d must be smaller than --a (out_of_domain)");
  expect_usage_error("kirya --g 3.71 --mu 0.6 --a 0.01 --d 0.001 --porosity 1 --json",
                     "--porosity");
  expect_usage_error("kirya --g 3.71 --mu 0.6 --a 0.01 --d 0.001 --bogus 1 --json", "--bogus");
  expect_usage_error("beverloo --g 9.81 --D 0.001 --d 0.001 --json",
                     "--D must be larger than --k times --d");
  expect_usage_error("beverloo --g 9.81 --D 0.01 --d 0.001 --shape slot --json", "--length");
  expect_usage_error("beverloo --g 9.81 --D 0.01 --d 0.001 --shape hexagon --json", "--shape");
  expect_usage_error("beverloo --g 9.81 --D 0.01 --d 0.001 --k -1 --json", "--k");
  expect_usage_error("dla --xi 0.3 --Q 0.003 --a 0.1 --alpha 3.2 --json", "--alpha");
  expect_usage_error("dla --xi 0.3 --Q -0.003 --a 0.1 --alpha 1 --json", "--Q");
  expect_usage_error("dla --xi 0.3 --Q 0.003 --a 0.1 --alpha 1 --t -1 --json", "--t");
  expect_usage_error("dla --xi 0.3 --Q 0.003 --a 0.002 --alpha 1 --json", "--h");
  expect_usage_error("dose --mass 0.1 --mu 0.6 --a 0.01 --d 0.001 --json", "--g and --profile-csv");
  expect_usage_error("dose --mass 0 --g 1 --mu 0.6 --a 0.01 --d 0.001 --json", "--mass");
  expect_usage_error("dose --mass 0.1 --g 1 --model table --json", "--model");
  expect_usage_error(
      "dose --mass 0.1 --profile-csv /nonexistent/p.csv --mu 0.6 --a 0.01 --d 0.001 --json",
      "/nonexistent/p.csv");
  expect_usage_error("demo --fast", "--fast");
}

// Outside the models' accepted domain (flightlib domain.hpp): exit 2 naming the bound.
TEST(ModelsCli, InputsOutsideTheAcceptedDomainNameTheBound) {
  expect_usage_error("kirya --g 0.05 --mu 0.6 --a 0.01 --d 0.001", "g outside [0.01, 4] g0");
  expect_usage_error("kirya --g 9.81 --mu 1.5 --a 0.01 --d 0.001", "mu outside [0.05, 1.2]");
  expect_usage_error("kirya --g 9.81 --mu 0.6 --a 0.005 --d 0.002", "a below 3 d");
  expect_usage_error("kirya --g 9.81 --mu 0.6 --a 0.01 --d 0.001 --length 0.5",
                     "length outside [1, 100] mm");
  expect_usage_error("beverloo --g 9.81 --D 0.004 --d 0.0015", "D below 2 k d");
  expect_usage_error("beverloo --g 9.81 --D 0.2 --d 0.001", "D outside [2, 100] mm");
  expect_usage_error("beverloo --g 9.81 --D 0.01 --d 0.001 --C 3", "C outside [0.2, 1.5]");
  expect_usage_error("dla --xi 0.3 --Q 0.003 --a 0.1 --alpha 3 --h 0.001",
                     "alpha outside [pi/12, 2 pi/3] rad");
  expect_usage_error("dla --xi 2 --Q 0.003 --a 0.1 --alpha 1 --h 0.001", "xi outside [0.01, 1] m");
  expect_usage_error("dose --mass 20 --g 3.71 --mu 0.6 --a 0.01 --d 0.001",
                     "mass outside [1e-5, 10] kg");
  expect_usage_error("dose --mass 0.05 --g 3.71 --mu 0.6 --a 0.01 --d 0.001 --t-start 2e6",
                     "t_start outside +-1e6 s");
  const std::string steep =
      write_temp("dose_profile_steep_models_cli.csv", "t_s,g_m_s2\n0,9.81\n1,50\n");
  expect_usage_error("dose --mass 0.05 --profile-csv " + steep + " --mu 0.6 --a 0.01 --d 0.001",
                     "a profile g outside [0, 4] g0");
  // The edges themselves are inside.
  run_json("dose --mass 10 --g 3.71 --mu 0.6 --a 0.01 --d 0.001");
  run_json("kirya --g 39.2266 --mu 1.2 --a 0.1 --d 0.003");
  run_json("beverloo --g 0.0980665 --D 0.002 --d 0.0005 --k 2 --C 0.2");
}
