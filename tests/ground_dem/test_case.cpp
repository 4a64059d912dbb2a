// Whole cases (run_case): a settled column's overlaps, determinism across thread counts,
// checkpoint + resume equal to the uninterrupted run, inputs that are refused.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "dosekit/dem/case/run.hpp"
#include "dosekit/dem/engine/contact/contact_batch.hpp"

namespace dem = dosekit::dem;

namespace {

// A small silo (8 mm box, 4 mm orifice, 250 grains of 1 mm) with a soft spring (200 N/m) so
// that a discharge fits in a few seconds of CPU.
dem::CaseConfig small_silo() {
  dem::CaseConfig c = dem::default_case("silo");
  c.width_m = 8e-3;
  c.orifice_m = 4e-3;
  c.particles = 250;
  c.stiffness_n_m = 200.0;
  c.settle_t_max_s = 0.15;
  c.t_max_s = 0.06;
  c.seed = 42;
  return c;
}

std::string temp_dir(const std::string& name) {
  const std::string d = std::string(DOSEKIT_BINARY_DIR) + "/dem_case_" + name;
  std::filesystem::remove_all(d);
  return d;
}

void expect_same_result(const dem::CaseResult& a, const dem::CaseResult& b) {
  EXPECT_EQ(a.particles, b.particles);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.porosity, b.porosity);
  EXPECT_EQ(a.mass_rate_kg_s, b.mass_rate_kg_s);
  EXPECT_EQ(a.mass_discharged_kg, b.mass_discharged_kg);
  EXPECT_EQ(a.worst_overlap_rel, b.worst_overlap_rel);
  EXPECT_EQ(a.stop_reason, b.stop_reason);
  ASSERT_EQ(a.discharge.size(), b.discharge.size());
  for (std::size_t k = 0; k < a.discharge.size(); ++k) {
    ASSERT_EQ(a.discharge[k], b.discharge[k]) << "event " << k;
  }
}

}  // namespace

TEST(Case, SettledColumnNeverOverlapsMoreThanOnePercentOfADiameterAtTheDefaultStep) {
  dem::CaseConfig c = dem::default_case("silo");  // default stiffness 1e4 N/m, auto step
  c.width_m = 8e-3;
  c.orifice_m = 4e-3;
  c.particles = 400;  // ~ 10 layers
  c.settle_t_max_s = 0.12;
  c.t_max_s = 1e-3;  // settle, open, stop: the column is what is checked
  const dem::CaseResult r = dem::run_case(c);
  std::printf("worst overlap / d = %.3g (dt %.3g s, %zu grains)\n", r.worst_overlap_rel, r.dt_s,
              r.particles);
  EXPECT_EQ(r.particles, 400U);
  EXPECT_GT(r.worst_overlap_rel, 0.0);
  EXPECT_LT(r.worst_overlap_rel, 0.01);
  EXPECT_GT(r.porosity, 0.3);
  EXPECT_LT(r.porosity, 0.5);
}

TEST(Case, SameInputsAndSeedGiveBitIdenticalResultsOnOneAndTwoThreads) {
  dem::CaseConfig c = small_silo();
  c.particles = 150;
  c.t_max_s = 0.03;
  c.threads = 1;
  const dem::CaseResult one = dem::run_case(c);
  c.threads = 2;
  const dem::CaseResult two = dem::run_case(c);
  ASSERT_GT(one.discharge.size(), 10U) << "the case must discharge for the check to mean anything";
  expect_same_result(one, two);
  c.seed = 43;  // and a different seed does change the outcome
  c.threads = 1;
  const dem::CaseResult other = dem::run_case(c);
  EXPECT_NE(other.porosity, one.porosity);
}

TEST(Case, TheSimdContactKernelGivesTheScalarLawsResultBitForBit) {
  // The linear law runs in SIMD lanes across contacts (contact_batch.hpp); DOSEKIT_DEM_SIMD=off
  // evaluates each contact with the scalar ContactModel::eval. A whole discharge must agree.
  ::unsetenv("DOSEKIT_DEM_SIMD");  // a cap set by whoever runs the tests would hide the kernel
  dem::CaseConfig c = small_silo();
  c.particles = 150;
  c.t_max_s = 0.03;
  ASSERT_NE(dem::batch_kernel_for(dem::ContactModel{}), dem::BatchKernel::generic);
  const dem::CaseResult simd = dem::run_case(c);
  ::setenv("DOSEKIT_DEM_SIMD", "off", 1);
  const dem::CaseResult scalar = dem::run_case(c);
  ::unsetenv("DOSEKIT_DEM_SIMD");
  ASSERT_GT(simd.discharge.size(), 10U) << "the case must discharge for the check to mean anything";
  expect_same_result(simd, scalar);
}

TEST(Case, ResumedRunEqualsTheUninterruptedRunBitForBit) {
  dem::CaseConfig c = small_silo();
  c.checkpoint_every = 4000;
  c.out_dir = temp_dir("full");
  const dem::CaseResult full = dem::run_case(c);
  ASSERT_GT(full.steps, 20000U);
  c.out_dir = temp_dir("killed");
  c.kill_after_steps = 16000;  // past the gate opening (settling takes ~ 15000 steps)
  const dem::CaseResult killed = dem::run_case(c);
  EXPECT_EQ(killed.stop_reason, dem::StopReason::killed);
  EXPECT_EQ(killed.steps, 16000U);
  const dem::CaseResult resumed = dem::resume_case(c.out_dir, {}, 0, 2);
  expect_same_result(full, resumed);
}

TEST(Case, InitialBedFromFileIsDischargedAsGiven) {
  dem::CaseConfig c = small_silo();
  c.out_dir = temp_dir("bed");
  c.t_max_s = 0.01;
  const dem::CaseResult first = dem::run_case(c);
  ASSERT_TRUE(std::filesystem::exists(c.out_dir + "/bed.csv"));
  dem::CaseConfig again = small_silo();
  again.init_bed_csv = c.out_dir + "/bed.csv";
  again.particles = 1;  // ignored with a bed file
  again.t_max_s = 0.01;
  const dem::CaseResult second = dem::run_case(again);
  EXPECT_EQ(second.particles, first.particles);
  EXPECT_NEAR(second.porosity, first.porosity, 0.02);
}

TEST(Case, RefusesInputsOutOfDomainNamingTheField) {
  dem::CaseConfig c = small_silo();
  c.orifice_m = 0.02;  // wider than the 8 mm box
  try {
    (void)dem::run_case(c);
    FAIL();
  } catch (const dem::ConfigError& e) {
    EXPECT_EQ(e.field(), "width_m");
  }
  c = small_silo();
  c.restitution = 0.0;
  EXPECT_THROW((void)dem::run_case(c), dem::ConfigError);
  c = small_silo();
  c.checkpoint_every = 10;  // without an output directory
  EXPECT_THROW((void)dem::run_case(c), dem::ConfigError);
}

TEST(Case, ContactLawIsReadAndWrittenByNameAndAnUnknownNameIsRefused) {
  dem::CaseConfig c = small_silo();
  dem::set_field(c, "contact", "hertz");
  EXPECT_EQ(c.contact, dem::ContactLaw::hertz);
  EXPECT_NE(dem::config_to_json(c).find("\"contact\":\"hertz\""), std::string::npos);
  try {
    dem::set_field(c, "contact", "hooke");
    FAIL();
  } catch (const dem::ConfigError& e) {
    EXPECT_EQ(e.field(), "contact");
    EXPECT_STREQ(e.what(), "contact must be linear or hertz, got 'hooke'");
  }
  EXPECT_EQ(c.contact, dem::ContactLaw::hertz);  // a refused value changes nothing
  EXPECT_STREQ(dem::to_string(dem::StopReason::jammed), "jammed");
}

TEST(Case, RefusesACaseThatCannotBeADischarge) {
  dem::CaseConfig c = small_silo();
  c.orifice_m = 0.5e-3;  // narrower than the 1 mm grains
  try {
    dem::validate(c);
    FAIL();
  } catch (const dem::ConfigError& e) {
    EXPECT_EQ(e.field(), "orifice_m");
    EXPECT_NE(std::string(e.what()).find("largest grain"), std::string::npos) << e.what();
  }
  // The largest grain of the default distribution is 1.6 x 2 / 2.6 mm = 1.2308 mm.
  c.orifice_m = 1.25e-3;
  EXPECT_NO_THROW(dem::validate(c));
  c.orifice_m = 1.2e-3;
  EXPECT_THROW(dem::validate(c), dem::ConfigError);
}

TEST(Case, AFig8FillThatDoesNotFitItsBoxIsRefusedSayingHowManyFit) {
  dem::CaseConfig c = dem::default_case("fig8");
  const std::int64_t fit = dem::fig8_capacity_grains(c);
  // 35 x 35 x 18 mm box over the 35 -> 22 -> 10 mm stages: 26,427 mm^3; at porosity 0.45,
  // 1 mm grains of sd 0.1 (0.5393 mm^3 each) -> 26,951 grains.
  EXPECT_EQ(fit, 26951);
  c.particles = fit;
  EXPECT_NO_THROW(dem::validate(c));
  c.particles = fit + 1;
  try {
    dem::validate(c);
    FAIL();
  } catch (const dem::ConfigError& e) {
    EXPECT_EQ(e.field(), "particles");
    EXPECT_NE(std::string(e.what()).find("26951 fit"), std::string::npos) << e.what();
  }
  c.box_height_m = 36e-3;  // a taller box holds more
  EXPECT_NO_THROW(dem::validate(c));
}
