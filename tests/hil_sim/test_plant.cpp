// The bench plant: ground table interpolation (and the shipped table's provenance), flow,
// gate, emptying, and the jam process's rates.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "dosekit/flight/beverloo.hpp"
#include "dosekit/hil/ground_table.hpp"
#include "dosekit/hil/plant.hpp"
#include "dosekit/hil/profile.hpp"

using namespace dosekit::hil;

namespace {
GroundTable two_rows() {
  return GroundTable::from_csv_text(
      "g_m_s2,mass_rate_kg_s,mass_rate_ci95_kg_s,t_empty_s,jam_fraction,runs\n"
      "1,0.001,0,0,0,0\n4,0.004,0,0,0,0\n",
      "t.csv");
}
PlantConfig no_jams() {
  PlantConfig c;
  c.jam_rate_max_per_s = 0.0;
  return c;
}
}  // namespace

TEST(GroundTable, InterpolatesLinearlyAndExtrapolatesBySqrtG) {
  const auto t = two_rows();
  EXPECT_DOUBLE_EQ(t.mass_rate_kg_s(2.5), 0.0025);
  EXPECT_DOUBLE_EQ(t.mass_rate_kg_s(0.25), 0.001 * 0.5);  // sqrt(0.25 / 1)
  EXPECT_DOUBLE_EQ(t.mass_rate_kg_s(16.0), 0.004 * 2.0);  // sqrt(16 / 4)
  EXPECT_DOUBLE_EQ(t.mass_rate_kg_s(0.0), 0.0);
  EXPECT_DOUBLE_EQ(t.mass_rate_kg_s(-3.0), 0.0);
}

TEST(GroundTable, RejectsBadRowsNamingTheLine) {
  const std::string h = "g_m_s2,mass_rate_kg_s,mass_rate_ci95_kg_s,t_empty_s,jam_fraction,runs\n";
  auto err = [](const std::string& text) -> std::string {
    try {
      (void)GroundTable::from_csv_text(text, "t.csv");
    } catch (const TableError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(err(h + "1,1,0,0,0,0\n1,2,0,0,0,0\n").find("t.csv:3"), std::string::npos);
  EXPECT_NE(err(h + "1,1,0,0,0,0\n2,-1,0,0,0,0\n").find("t.csv:3"), std::string::npos);
  EXPECT_NE(err(h + "1,1,0,0,0\n").find("t.csv:2"), std::string::npos);
  EXPECT_NE(err("g,rate\n1,1\n").find("t.csv:1"), std::string::npos);
}

TEST(GroundTable, ShippedTableIsFlightlibBeverlooForTheDocumentedStation) {
  // hil_sim/data/README.md: 3D circular orifice D = 4 mm, grains d = 0.3 mm, C = 0.58,
  // k = 1.5, sandstone 2900 kg/m^3, porosity 0.36.
  const auto t = GroundTable::shipped();
  ASSERT_GE(t.rows().size(), 10u);
  // Rows below flightlib's accepted g (0.01 g0, domain.hpp) are checked by W's sqrt(g) law
  // from the lowest accepted g, as the plant evaluates them.
  namespace dm = dosekit::flight::domain;
  for (const auto& row : t.rows()) {
    dosekit::flight::BeverlooParams<double> p;
    p.g_m_s2 = std::max(row.g_m_s2, dm::kGMin);
    p.D_m = 0.004;
    p.d_m = 0.0003;
    dosekit::flight::Material<double> m;
    const auto w0 = dosekit::flight::beverloo_mass_rate(p, m);
    ASSERT_TRUE(w0.has_value()) << "g = " << row.g_m_s2;
    const double w = *w0 * std::sqrt(row.g_m_s2 / p.g_m_s2);
    EXPECT_NEAR(row.mass_rate_kg_s, w, 1e-9 * w) << "g = " << row.g_m_s2;
    EXPECT_NEAR(row.t_empty_s, 0.2 / w, 1e-6 * row.t_empty_s);
    EXPECT_NEAR(beverloo_station_rate_kg_s(row.g_m_s2), w, 1e-12 * w);
  }
}

TEST(Plant, DeliversTheTableRateWithTheGateOpenAndNothingWithItShut) {
  Plant p(two_rows(), no_jams(), 1);
  for (int i = 0; i < 1000; ++i) p.step(i * 1e-3, 1e-3, 2.5, false, false);
  EXPECT_EQ(p.delivered_kg(), 0.0);
  for (int i = 0; i < 1000; ++i) p.step(1.0 + i * 1e-3, 1e-3, 2.5, true, false);
  EXPECT_NEAR(p.delivered_kg(), 0.0025, 1e-12);  // 1 s at 2.5 g/s
  EXPECT_NEAR(p.hopper_kg(), 0.2 - 0.0025, 1e-12);
}

TEST(Plant, HopperEmptiesAndThenDeliversNoMore) {
  PlantConfig c = no_jams();
  c.hopper_mass_kg = 0.001;
  Plant p(two_rows(), c, 1);
  for (int i = 0; i < 2000; ++i) p.step(i * 1e-3, 1e-3, 4.0, true, false);  // 4 g/s for 2 s
  EXPECT_TRUE(p.empty());
  EXPECT_DOUBLE_EQ(p.delivered_kg(), 0.001);
  EXPECT_EQ(p.flow_kg_s(), 0.0);
}

TEST(Plant, JamHazardIsHighestAtLowGAndZeroAboveTheLimit) {
  Plant p(GroundTable::shipped(), PlantConfig{}, 1);
  EXPECT_DOUBLE_EQ(p.jam_rate_per_s(0.0), 0.15);
  EXPECT_NEAR(p.jam_rate_per_s(kG0 / 6.0), 0.15 * std::pow(1.0 - 1.0 / 3.0, 2), 1e-12);
  EXPECT_EQ(p.jam_rate_per_s(0.5 * kG0), 0.0);
  EXPECT_EQ(p.jam_rate_per_s(kG0), 0.0);
  // Gravity clears only above 1 g0; the vibrator needs some gravity to work.
  EXPECT_EQ(p.clear_rate_gravity_per_s(kG0), 0.0);
  EXPECT_DOUBLE_EQ(p.clear_rate_gravity_per_s(2.0 * kG0), 3.0);
  EXPECT_DOUBLE_EQ(p.clear_rate_vibration_per_s(0.0), 0.0);
  EXPECT_DOUBLE_EQ(p.clear_rate_vibration_per_s(kG0 / 6.0), 2.0 / 6.0);
}

TEST(Plant, JamsAtLunarGStayUntilTwoGClearsThem) {
  Plant p(GroundTable::shipped(), PlantConfig{}, 7);
  double t = 0.0;
  for (; t < 200.0 && !p.jammed(); t += 1e-3) p.step(t, 1e-3, kG0 / 6.0, true, false);
  ASSERT_TRUE(p.jammed());
  const double mass = p.delivered_kg();
  for (int i = 0; i < 20000; ++i, t += 1e-3) p.step(t, 1e-3, kG0 / 6.0, true, false);  // 20 s more
  EXPECT_TRUE(p.jammed());  // no vibrator, lunar g: nothing clears it
  EXPECT_EQ(p.delivered_kg(), mass);
  for (int i = 0; i < 5000 && p.jammed(); ++i, t += 1e-3) p.step(t, 1e-3, 2.0 * kG0, true, false);
  EXPECT_FALSE(p.jammed());
  ASSERT_EQ(p.jams().size(), 1u);
  EXPECT_EQ(p.jams()[0].cleared_by, "gravity");
}

TEST(Plant, MeanTimeToJamMatchesTheHazardRate) {
  // Independent check of the discretised hazard: at lunar g the waiting time to a jam is
  // exponential with rate lambda; the mean of 400 seeded waits is within 4 standard errors.
  PlantConfig c;
  c.hopper_mass_kg = 1e3;
  const double g = kG0 / 6.0;
  double sum = 0.0;
  const int n = 400;
  double lambda = 0.0;
  for (int s = 0; s < n; ++s) {
    Plant p(GroundTable::shipped(), c, static_cast<std::uint64_t>(1000 + s));
    lambda = p.jam_rate_per_s(g);
    double t = 0.0;
    while (!p.jammed() && t < 1e3) {
      p.step(t, 1e-2, g, true, false);
      t += 1e-2;
    }
    sum += p.jams().at(0).t_start_s;
  }
  const double mean = sum / n;
  const double expected = 1.0 / lambda;  // 15 s
  EXPECT_NEAR(mean, expected, 4.0 * expected / std::sqrt(n));
}

TEST(Plant, SameSeedSameJams) {
  auto run = [](std::uint64_t seed) {
    Plant p(GroundTable::shipped(), PlantConfig{}, seed);
    for (int i = 0; i < 60000; ++i) p.step(i * 1e-3, 1e-3, kG0 / 6.0, true, i % 2000 < 1000);
    return p.jams();
  };
  const auto a = run(3), b = run(3), c = run(4);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].t_start_s, b[i].t_start_s);
  EXPECT_FALSE(a.size() == c.size() && !a.empty() && a[0].t_start_s == c[0].t_start_s);
}

TEST(Plant, ModelFlowLawReplacesTheTableAndMatchesItAtTheRows) {
  const auto table = GroundTable::shipped();
  for (const auto& row : table.rows()) {
    EXPECT_NEAR(beverloo_station_rate_kg_s(row.g_m_s2), row.mass_rate_kg_s,
                1e-9 * row.mass_rate_kg_s);
  }
  EXPECT_EQ(beverloo_station_rate_kg_s(0.0), 0.0);
  PlantConfig c = no_jams();
  c.flow_law = [](double g) { return 1e-3 * g; };
  c.flow_scale = 0.5;
  EXPECT_DOUBLE_EQ(plant_rate_kg_s(c, table, 2.0), 1e-3);
  Plant p(table, c, 1);
  for (int i = 0; i < 1000; ++i) p.step(i * 1e-3, 1e-3, 2.0, true, false);
  EXPECT_NEAR(p.delivered_kg(), 1e-3, 1e-12);
}
