// The constant head (CaseConfig::head_m) and the dense packing protocol: refusals, the grains
// that leave are put back and the fill holds, the rate stays steady under the head, the run
// stops once its steady window is tight, determinism and resume, the dense bed's porosity.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "dosekit/dem/case/run.hpp"

namespace dem = dosekit::dem;

namespace {

// An 8 mm square silo with a 4 mm orifice and a soft spring (200 N/m): about 640 grains/s
// leave at 1 g, so a few tenths of a second of discharge cost seconds of CPU.
dem::CaseConfig headed_silo() {
  dem::CaseConfig c = dem::default_case("silo");
  c.width_m = 8e-3;
  c.orifice_m = 4e-3;
  c.stiffness_n_m = 200.0;
  c.head_m = 9e-3;  // 2.25 D
  c.particles = 0;  // as many as the head needs
  c.settle_t_max_s = 0.25;
  c.t_max_s = 0.5;
  c.steady_ci_rel = 0.0;  // to t_max
  c.seed = 7;
  return c;
}

std::string temp_dir(const std::string& name) {
  const std::string d = std::string(DOSEKIT_BINARY_DIR) + "/dem_head_" + name;
  std::filesystem::remove_all(d);
  return d;
}

// The discharged mass at time t (the last event at or before it).
double mass_at(const dem::CaseResult& r, double t) {
  double m = 0.0;
  for (const auto& [te, me] : r.discharge) {
    if (te > t) break;
    m = me;
  }
  return m;
}

}  // namespace

TEST(Head, AHeadAboveTheContainerIsRefusedNamingTheContainersTop) {
  dem::CaseConfig c = headed_silo();
  c.head_m = 0.019;  // the silo's box is 18 mm high
  try {
    dem::validate(c);
    FAIL();
  } catch (const dem::ConfigError& e) {
    EXPECT_EQ(e.field(), "head_m");
    EXPECT_NE(std::string(e.what()).find("container's top is 0.018"), std::string::npos)
        << e.what();
  }
  c.head_m = 0.018;
  EXPECT_NO_THROW(dem::validate(c));
  dem::CaseConfig f = dem::default_case("fig8");  // 2 x 4 mm stages + 18 mm box
  EXPECT_DOUBLE_EQ(dem::container_top_m(f), 0.026);
  f.particles = 0;
  f.head_m = 0.0265;
  EXPECT_THROW(dem::validate(f), dem::ConfigError);
  f.head_m = -1e-3;
  EXPECT_THROW(dem::validate(f), dem::ConfigError);
}

TEST(Head, TooFewGrainsForTheHeadAreRefusedSayingHowManyItNeeds) {
  dem::CaseConfig c = headed_silo();
  const std::int64_t need = dem::head_fill_grains(c);
  // 8 x 8 mm x (9 + 2 x 1.2308) mm at porosity 0.36 over 0.5393 mm^3 grains.
  EXPECT_EQ(need, 871);
  c.particles = need - 1;
  try {
    dem::validate(c);
    FAIL();
  } catch (const dem::ConfigError& e) {
    EXPECT_EQ(e.field(), "particles");
    EXPECT_NE(std::string(e.what()).find("needs at least 871 grains"), std::string::npos)
        << e.what();
  }
  c.particles = need;
  EXPECT_NO_THROW(dem::validate(c));
  c.head_m = 0.0;  // "as many as the head needs" without a head means nothing
  c.particles = 0;
  EXPECT_THROW(dem::validate(c), dem::ConfigError);
}

TEST(Head, EveryGrainThatLeavesIsPutBackAndTheRateHoldsWhileADrainingBedSlows) {
  dem::CaseConfig c = headed_silo();
  c.t_max_s = 1.2;
  const dem::CaseResult held = dem::run_case(c);
  std::printf("head: %zu grains, %llu out, %llu back, most waiting %llu\n", held.particles,
              static_cast<unsigned long long>(held.grains_discharged),
              static_cast<unsigned long long>(held.reinserted),
              static_cast<unsigned long long>(held.reinsert_pending_max));
  // More grains leave than the bed held: only the grains put back can do that.
  ASSERT_GT(held.grains_discharged, held.particles);
  // Grains wait at most a batch (one fall time's outflow, fewer than the layer's 25 sites).
  EXPECT_GE(held.reinserted + held.reinsert_pending_max, held.grains_discharged);
  EXPECT_LE(held.reinserted, held.grains_discharged);
  EXPECT_LT(held.reinsert_pending_max, 25U);
  // The same bed draining: the same grains, no head. Over [0.8, 1.2] s its rate has fallen
  // far below that of [0.1, 0.5] s as the bed empties; under the head the two agree (the
  // flow out of a D = 4 d orifice fluctuates by +-20 % over 0.1 s, hence the long windows).
  dem::CaseConfig drain = c;
  drain.head_m = 0.0;
  drain.particles = static_cast<std::int64_t>(held.particles);
  const dem::CaseResult drained = dem::run_case(drain);
  auto rate = [](const dem::CaseResult& r, double a, double b) {
    return (mass_at(r, b) - mass_at(r, a)) / (b - a);
  };
  const double held_ratio = rate(held, 0.8, 1.2) / rate(held, 0.1, 0.5);
  const double drain_ratio = rate(drained, 0.8, 1.2) / rate(drained, 0.1, 0.5);
  std::printf("late / early rate: head %.3f, draining %.3f\n", held_ratio, drain_ratio);
  EXPECT_GT(held_ratio, 0.8);
  EXPECT_LT(held_ratio, 1.25);
  EXPECT_LT(drain_ratio, 0.5);
  EXPECT_EQ(drained.reinserted, 0U);
  ASSERT_TRUE(held.steady.has_value()) << held.steady_reason;
}

TEST(Head, AHeadedRunStopsOnceItsSteadyWindowIsTightAndReportsIt) {
  dem::CaseConfig c = headed_silo();
  c.t_max_s = 3.0;
  c.steady_ci_rel = 0.08;
  const dem::CaseResult r = dem::run_case(c);
  ASSERT_TRUE(r.steady.has_value()) << r.steady_reason;
  EXPECT_EQ(r.stop_reason, dem::StopReason::steady);
  EXPECT_LE(r.steady->mass_rate_ci95_kg_s, 0.08 * r.steady->mass_rate_kg_s);
  EXPECT_TRUE(r.mass_rate_steady);
  EXPECT_EQ(r.mass_rate_kg_s, r.steady->mass_rate_kg_s);
  EXPECT_LT(r.discharge.back().first, 2.5);  // it stopped before t_max
  const std::string json = dem::result_to_json(r);
  EXPECT_NE(json.find("\"stop_reason\":\"steady\""), std::string::npos);
  EXPECT_NE(json.find("\"head_m\":0.00899"), std::string::npos) << json;
}

TEST(Head, AHeadedRunIsBitIdenticalOnTwoThreadsAndAfterAResume) {
  dem::CaseConfig c = headed_silo();
  c.t_max_s = 0.2;
  c.checkpoint_every = 5000;
  c.out_dir = temp_dir("full");
  const dem::CaseResult full = dem::run_case(c);
  ASSERT_GT(full.reinserted, 20U);
  c.out_dir = temp_dir("killed");
  c.kill_after_steps = static_cast<std::int64_t>(full.steps) - 8000;  // mid-discharge
  const dem::CaseResult killed = dem::run_case(c);
  ASSERT_EQ(killed.stop_reason, dem::StopReason::killed);
  const dem::CaseResult resumed = dem::resume_case(c.out_dir, {}, 0, 2);
  EXPECT_EQ(resumed.steps, full.steps);
  EXPECT_EQ(resumed.reinserted, full.reinserted);
  EXPECT_EQ(resumed.grains_discharged, full.grains_discharged);
  ASSERT_EQ(resumed.discharge, full.discharge);
}

TEST(Head, ABedFileBelowTheHeadIsRefused) {
  dem::CaseConfig c = headed_silo();
  c.head_m = 0.0;
  c.particles = 200;  // about 3 mm deep
  c.t_max_s = 1e-3;
  c.out_dir = temp_dir("low_bed");
  dem::run_case(c);
  dem::CaseConfig again = headed_silo();
  again.init_bed_csv = c.out_dir + "/bed.csv";
  try {
    dem::run_case(again);
    FAIL();
  } catch (const dem::ConfigError& e) {
    EXPECT_EQ(e.field(), "head_m");
    EXPECT_NE(std::string(e.what()).find("below the head"), std::string::npos) << e.what();
  }
}

TEST(Packing, TheDenseProtocolPacksToThePapersPorosityAndThePouredOneDoesNot) {
  // A 16 mm square silo, 1 mm grains (sd 0.1), 2,500 grains: about 9 mm deep, so the
  // porosity slab (2 d above the floor to 2 d below the top) spans several layers.
  dem::CaseConfig c = dem::default_case("silo");
  c.width_m = 16e-3;
  c.orifice_m = 4e-3;
  c.particles = 2500;
  c.stiffness_n_m = 1000.0;
  c.settle_t_max_s = 0.6;
  c.t_max_s = 1e-3;
  c.packing = dem::Packing::dense;
  const dem::CaseResult dense = dem::run_case(c);
  c.packing = dem::Packing::poured;
  const dem::CaseResult poured = dem::run_case(c);
  std::printf("porosity: dense %.4f, poured %.4f\n", dense.porosity, poured.porosity);
  EXPECT_NEAR(dense.porosity, 0.36, 0.01);
  EXPECT_GT(poured.porosity, 0.40);
  EXPECT_EQ(dense.packing, dem::Packing::dense);
}
