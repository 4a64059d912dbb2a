// Discharge of the flat-bottomed silo at 1 g, 0.38 g and 0.16 g: the mass flow rate scales as
// g^(1/2) (Beverloo; Ozaki et al. 2023 measured sqrt(g) from 0.063 g to 2 g on the ISS) and
// the Beverloo constant with k = 1.5, fitted to the three runs, lies in 0.5-0.7.
//
// The orifice is square, so C is the one of the project's square form (sweep_fit.hpp, as
// flightlib's beverloo.hpp): W = C rho_b sqrt(g) (4/pi) (a - k d)^(5/2), the circle's law on
// 4/pi times the area, which is what Beverloo's C (calibrated on circular orifices) refers
// to. (Writing the square's side for the circle's diameter, as this test once did, reads C
// 4/pi too high: 0.71 +- 0.035 over seven beds, docs/ground_dem.md.)
//
// Case (docs/ground_dem.md): 16 mm square box, 6 mm square orifice (D/d = 6), 2000 grains of
// 1 mm (sd 10 %, max/min 1.6), mu = 0.6, e = 0.5, kn = 200 N/m (soft, to keep the test to
// seconds; worst overlap stays < 3 % of d). The bed is settled once at 1 g and the same bed is
// discharged at each g; the rate is the slope of the discharged mass between 20 % and 80 % of
// what left in a window of 0.25 s / sqrt(g/g0).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "dosekit/dem/case/run.hpp"
#include "dosekit/dem/sweep/fit.hpp"
#include "dosekit/flight/units.hpp"

namespace dem = dosekit::dem;

TEST(SiloScaling, MassRateScalesAsSqrtGAndBeverlooConstantIsInRange) {
  using dosekit::flight::kG0;
  dem::CaseConfig base = dem::default_case("silo");
  base.width_m = 16e-3;
  base.orifice_m = 6e-3;
  base.particles = 2000;
  base.stiffness_n_m = 200.0;
  base.settle_t_max_s = 0.3;
  base.threads = 1;
  base.seed = 11;
  base.out_dir = std::string(DOSEKIT_BINARY_DIR) + "/dem_silo_bed";
  std::filesystem::remove_all(base.out_dir);
  base.t_max_s = 1e-4;  // settle only
  (void)dem::run_case(base);
  const std::string bed = base.out_dir + "/bed.csv";
  ASSERT_TRUE(std::filesystem::exists(bed));

  std::vector<double> lg, lw;
  std::vector<dem::RatePoint> points;
  double rho_b = 0.0;
  for (double rel : {1.0, 0.38, 0.16}) {
    dem::CaseConfig c = base;
    c.out_dir.clear();
    c.init_bed_csv = bed;
    c.g_m_s2 = rel * kG0;
    c.t_max_s = 0.25 / std::sqrt(rel);
    c.jam_window_s = 0.1 / std::sqrt(rel);
    const dem::CaseResult r = dem::run_case(c);
    ASSERT_FALSE(r.jammed) << "g = " << rel << " g0";
    ASSERT_GT(r.fit_points, 20U);
    dem::BeverlooGeometry geo;
    geo.bulk_density_kg_m3 = r.bulk_density_kg_m3;
    geo.orifice_m = c.orifice_m;
    geo.grain_diameter_m = c.diameter_m;
    geo.form = dem::OrificeForm::square;
    const double beverloo_c = r.mass_rate_kg_s / (geo.factor() * std::sqrt(c.g_m_s2));
    std::printf(
        "g = %.2f g0: W = %.5g +- %.2g kg/s, porosity %.3f, C = %.3f, worst overlap %.3g d\n", rel,
        r.mass_rate_kg_s, r.mass_rate_ci95_kg_s, r.porosity, beverloo_c, r.worst_overlap_rel);
    points.push_back({c.g_m_s2, r.mass_rate_kg_s});
    rho_b += r.bulk_density_kg_m3 / 3.0;  // the same bed: equal to a part in 1e3
    lg.push_back(std::log(rel));
    lw.push_back(std::log(r.mass_rate_kg_s));
  }
  dem::BeverlooGeometry geo;
  geo.bulk_density_kg_m3 = rho_b;
  geo.orifice_m = base.orifice_m;
  geo.grain_diameter_m = base.diameter_m;
  geo.form = dem::OrificeForm::square;
  const dem::BeverlooFit fit = dem::fit_beverloo(points, geo);
  ASSERT_EQ(fit.status, "ok");
  std::printf("fitted Beverloo C (k = 1.5, n = 1/2): %.4f +- %.2g\n", fit.c_half, fit.c_half_se);
  EXPECT_GT(fit.c_half, 0.5);
  EXPECT_LT(fit.c_half, 0.7);
  // Least-squares exponent of W = A g^n.
  double mg = 0, mw = 0;
  for (std::size_t k = 0; k < lg.size(); ++k) mg += lg[k] / 3.0, mw += lw[k] / 3.0;
  double sgg = 0, sgw = 0;
  for (std::size_t k = 0; k < lg.size(); ++k)
    sgg += (lg[k] - mg) * (lg[k] - mg), sgw += (lg[k] - mg) * (lw[k] - mw);
  const double n = sgw / sgg;
  std::printf("fitted exponent of g: %.4f\n", n);
  EXPECT_NEAR(n, 0.50, 0.05);
}
