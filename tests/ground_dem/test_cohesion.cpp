// Cohesion laws (engine/contact/cohesion.hpp): SJKR and van der Waals against their formulas,
// the pull-off of a grain hanging under a wall or a grain, the work of adhesion of a pair
// pulled apart, --bond's strength, and a cohesive heap standing steeper than a dry one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <random>
#include <vector>

#include "dosekit/dem/case/config_fields.hpp"
#include "dosekit/dem/case/run.hpp"
#include "dosekit/dem/engine/contact/contact_batch.hpp"
#include "dosekit/dem/engine/contact/pull_off.hpp"
#include "dosekit/dem/engine/system.hpp"

namespace dem = dosekit::dem;

namespace {

constexpr double kD = 1.0e-3;  // grain diameter (m)
constexpr double kR = 0.5 * kD;
constexpr double kRho = 2900.0;
constexpr double kK = 1.0e4;  // linear stiffness (N/m)
constexpr double kYoung = 5.0e6, kPoisson = 0.25;

double grain_mass() {
  return kRho * std::numbers::pi / 6.0 * kD * kD * kD;
}

dem::ContactModel linear_vdw(double e, double hamaker, double s_min, double s_cut) {
  dem::ContactModel m;
  m.linear = dem::NormalLinear{kK, kK, dem::damping_ratio_from_restitution(e)};
  m.tangential.mu = 0.5;
  m.cohesion.law = dem::CohesionLaw::vdw;
  m.cohesion.hamaker_j = hamaker;
  m.cohesion.min_separation_m = s_min;
  m.cohesion.cutoff_m = s_cut;
  return m;
}

dem::ContactModel hertz_sjkr(double e, double k_c) {
  dem::ContactModel m;
  m.hertz = true;
  m.hertz_model.young_eff = kYoung / (2.0 * (1.0 - kPoisson * kPoisson));
  m.hertz_model.shear_eff = kYoung / (4.0 * (2.0 - kPoisson) * (1.0 + kPoisson));
  m.hertz_model.beta = dem::damping_ratio_from_restitution(e);
  m.tangential.mu = 0.5;
  m.cohesion.law = dem::CohesionLaw::sjkr;
  m.cohesion.energy_density_j_m3 = k_c;
  return m;
}

// Contact area from the geometry of two intersecting spheres (radius of the intersection
// circle a^2 = r_i^2 - x^2, x the distance from i's centre to the circle's plane), or of a
// sphere cut by a plane: independent of cohesion.hpp's factored form.
double area_geometric(double r_i, double r_j, double overlap) {
  if (r_j == 0.0) {
    const double dist = r_i - overlap;
    return std::numbers::pi * (r_i * r_i - dist * dist);
  }
  const double dist = r_i + r_j - overlap;
  const double x = (dist * dist + r_i * r_i - r_j * r_j) / (2.0 * dist);
  return std::numbers::pi * (r_i * r_i - x * x);
}

// The normal force on i (positive: repulsive) of `law` at rest at `overlap`, through the
// batch evaluator the pair pass runs (grain-grain) or the evaluator (grain-wall, r_j = 0).
double normal_force(const dem::ContactModel& law, double r_i, double r_j, double overlap) {
  const double r_eff = dem::effective_radius_m(r_i, r_j);
  if (r_j == 0.0) {
    dem::ContactHistory h;
    const dem::ContactOut o =
        law.eval({0, 0, 1}, overlap, r_i, 0.0, grain_mass(), r_eff, {}, {}, {}, 1e-6, h);
    return o.f.z;
  }
  dem::ContactBatch b{};
  b.n = 1;
  b.k[0] = 0;
  b.i[0] = 0;
  const double dist = r_i + r_j - overlap;
  b.dx[0] = 0.0, b.dy[0] = 0.0, b.dz[0] = dist, b.d2[0] = dist * dist;
  b.r_i[0] = r_i, b.r_j[0] = r_j, b.m_eff[0] = 0.5 * grain_mass();
  b.vx[0] = b.vy[0] = b.vz[0] = 0.0;
  b.wix[0] = b.wiy[0] = b.wiz[0] = b.wjx[0] = b.wjy[0] = b.wjz[0] = 0.0;
  b.xix[0] = b.xiy[0] = b.xiz[0] = 0.0;
  dem::Vec3 xi, m_roll;
  dem::eval_batch(dem::batch_kernel_for(law), law, 1e-6, dem::PairHistory{&xi, &m_roll}, b);
  return b.fz[0];
}

}  // namespace

TEST(CohesionVdw, ForceAgainstSeparationIsHamakersHeldBelowTheMinimumAndCutAtTheCutoff) {
  const double a_h = 1e-19, s_min = 4e-10, s_cut = 1e-5;
  const dem::ContactModel law = linear_vdw(0.5, a_h, s_min, s_cut);
  for (const double r_j : {kR, 0.7 * kR, 0.0}) {
    const double r_eff = r_j == 0.0 ? kR : kR * r_j / (kR + r_j);
    auto hamaker = [&](double s) { return a_h * r_eff / (6.0 * s * s); };
    // Gaps: the force acts before contact, falls as 1/s^2, vanishes from the cut-off on.
    for (const double s : {5e-10, 1e-9, 1e-8, 1e-7, 1e-6, 0.999 * s_cut}) {
      // The gap comes from the centres' distance (~1e-3 m): it is exact to ~1e-19 m only.
      EXPECT_NEAR(normal_force(law, kR, r_j, -s) / -hamaker(s), 1.0, 1e-12 + 4e-16 * kD / s)
          << "s = " << s;
    }
    EXPECT_EQ(normal_force(law, kR, r_j, -s_cut), 0.0);
    EXPECT_EQ(normal_force(law, kR, r_j, -2.0 * s_cut), 0.0);
    // Below s_min and in contact: held at F(s_min), the spring adds on top.
    EXPECT_NEAR(normal_force(law, kR, r_j, -2e-10) / -hamaker(s_min), 1.0, 1e-12);
    for (const double d : {1e-9, 1e-7, 1e-6}) {
      EXPECT_NEAR(normal_force(law, kR, r_j, d), kK * d - hamaker(s_min),
                  1e-12 * (kK * d + hamaker(s_min)) + kK * 4e-16 * kD)
          << "overlap " << d;
    }
  }
}

TEST(CohesionVdw, ThePairAndWallListsReachAsFarAsTheForce) {
  // A range (0.6 d) beyond the Verlet skin (0.25 d): a grain 0.4 d from another and 0.4 d
  // from a wall feels both at the first force pass.
  const double a_h = 1e-19, s_min = 4e-10, s_cut = 0.6 * kD, gap = 0.4 * kD;
  dem::System s;
  s.prm.pair = s.prm.wall = linear_vdw(0.5, a_h, s_min, s_cut);
  s.prm.dt_s = 1e-6;
  s.prm.skin_m = 0.25 * kD;
  s.prm.bounds = dem::Bounds{{-0.01, -0.01, -0.01}, {0.01, 0.01, 0.01}};
  s.gravity = dem::GravityProfile::constant({0, 0, 0});
  s.walls.push_back(dem::Wall::plane("floor", {0, 0, 0}, {0, 0, 1}));
  s.p.add(0, 0, kR + gap, kR, kRho);                 // above the floor
  s.p.add(kD + gap, 0, kR + gap, kR, kRho);          // beside the first grain
  s.p.add(0, 0.5 * (kD + gap), 5.0 * kD, kR, kRho);  // out of everyone's range
  s.setup();
  const double f_pair = a_h * 0.5 * kR / (6.0 * gap * gap);
  const double f_wall = a_h * kR / (6.0 * gap * gap);
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    const std::uint64_t id = s.p.id[i];
    const double fx = id == 0 ? f_pair : id == 1 ? -f_pair : 0.0;
    const double fz = id == 2 ? 0.0 : -f_wall;
    EXPECT_NEAR(s.p.fx[i], fx, 1e-9 * f_pair) << "grain " << id;
    EXPECT_NEAR(s.p.fz[i], fz, 1e-9 * f_wall) << "grain " << id;
  }
}

TEST(CohesionSjkr, ForceAgainstOverlapIsHertzLessEnergyDensityTimesContactArea) {
  const double k_c = 2e5;
  const dem::ContactModel law = hertz_sjkr(0.5, k_c);
  for (const double r_j : {kR, 0.6 * kR, 0.0}) {
    const double r_eff = r_j == 0.0 ? kR : kR * r_j / (kR + r_j);
    for (const double d : {1e-9, 1e-7, 1e-6, 1e-5, 5e-5}) {
      const double hertz =
          4.0 / 3.0 * law.hertz_model.young_eff * std::sqrt(r_eff) * d * std::sqrt(d);
      const double expected = hertz - k_c * area_geometric(kR, r_j, d);
      EXPECT_NEAR(normal_force(law, kR, r_j, d), expected, 1e-9 * std::abs(expected))
          << "r_j " << r_j << " overlap " << d;
    }
  }
  // No range: nothing once the grains part.
  EXPECT_EQ(law.cohesion.force_n(-1e-9, kR, kR, 0.5 * kR), 0.0);
  EXPECT_EQ(law.cohesion.range_m(), 0.0);
}

TEST(CohesionSimd, LawsWithCohesionRunTheScalarEvaluator) {
  EXPECT_EQ(dem::batch_kernel_for(linear_vdw(0.5, 1e-19, 4e-10, 1e-5)), dem::BatchKernel::generic);
  EXPECT_EQ(dem::batch_kernel_for(hertz_sjkr(0.5, 1e5)), dem::BatchKernel::generic);
}

namespace {

// A grain hanging at rest under a fixed body (a wall above it, or a frozen grain above it)
// while gravity grows slowly from g_from to g_to over t_ramp: the gravity (m/s^2) at which it
// parts (out of contact; for vdW, twice s_min away, where the force is a quarter of the hold).
double detach_gravity(const dem::ContactModel& law, bool under_grain, double g_from, double g_to,
                      double t_ramp) {
  dem::System s;
  s.prm.pair = law;
  s.prm.wall = law;
  const double m = grain_mass();
  const dem::PullOff po = dem::pull_off(law, kR, under_grain ? kR : 0.0);
  // Hertz: the stiffness 2 Y* sqrt(R* d) at four times the overlap of the peak.
  const double k_eff = law.hertz ? 2.0 * law.hertz_model.young_eff *
                                       std::sqrt(kR * std::max(4.0 * po.overlap_m, 1e-7))
                                 : kK;
  s.prm.dt_s = std::numbers::pi * std::sqrt(m / k_eff) / 50.0;
  s.prm.skin_m = 0.25 * kD;
  s.prm.bounds = dem::Bounds{{-0.01, -0.01, -0.02}, {0.01, 0.01, 0.01}};
  s.gravity = dem::GravityProfile::from_table({0.0, t_ramp}, {{0, 0, -g_from}, {0, 0, -g_to}});
  double top = 0.0;  // the surface the grain hangs from
  if (under_grain) {
    s.p.add(0, 0, kR, kR, kRho);
    s.p.freeze(0);
  } else {
    s.walls.push_back(dem::Wall::plane("ceiling", {0, 0, 0}, {0, 0, -1}));
  }
  s.p.add(0, 0, top - (kR - po.overlap_m), kR, kRho);
  s.gravity_t0_s = 0.0;
  s.setup();
  const double gone =
      top - kR -
      (law.cohesion.law == dem::CohesionLaw::vdw ? 2.0 * law.cohesion.min_separation_m : 0.0);
  const auto steps = static_cast<long>(1.2 * t_ramp / s.prm.dt_s);
  for (long k = 0; k < steps; ++k) {
    s.step();
    const std::size_t i = s.p.inv_m[0] > 0.0 ? 0 : 1;
    if (s.p.z[i] < gone) return -s.gravity.at(s.t_s).z;
  }
  return -1.0;
}

}  // namespace

TEST(CohesionPullOff, AGrainUnderAWallDetachesWhenItsWeightExceedsThePullOff) {
  // vdW on the linear spring and SJKR on Hertz: gravity ramps from Bo = 1/0.9 to Bo = 1/1.1
  // (Bo = pull-off / weight against the wall) over 0.2 s (Hertz: 1 s); the grain parts at Bo = 1
  // within 2 %.
  const dem::ContactModel laws[] = {linear_vdw(0.3, 1e-19, 4e-10, 1e-6), hertz_sjkr(0.3, 3e4)};
  for (const dem::ContactModel& law : laws) {
    const double f_pull = dem::pull_off(law, kR, 0.0).force_n;
    ASSERT_GT(f_pull, 0.0);
    const double g_star = f_pull / grain_mass();
    const double g = detach_gravity(law, false, 0.9 * g_star, 1.1 * g_star, law.hertz ? 1.0 : 0.2);
    ASSERT_GT(g, 0.0) << "never detached";
    const double bo = f_pull / (grain_mass() * g);
    std::printf("%s: pull-off %.4g N, detached at Bo = %.5f\n", law.hertz ? "sjkr" : "vdw", f_pull,
                bo);
    EXPECT_NEAR(bo, 1.0, 0.02);
  }
}

TEST(CohesionPullOff, BondSetsTheMeanGrainsPullOffToBTimesTheLunarWeightWhateverTheStiffness) {
  for (const auto model : {dem::CohesionModel::vdw, dem::CohesionModel::sjkr}) {
    for (const double stiffness : {1e3, 1e5}) {  // k_n (linear) or Young's modulus (Hertz)
      dem::CaseConfig c = dem::default_case("silo");
      c.cohesion_model = model;
      c.bond_lunar = 3.0;
      if (model == dem::CohesionModel::vdw) {
        c.stiffness_n_m = stiffness;
        c.vdw_cutoff_m = 1e-5;
      } else {
        c.contact = dem::ContactLaw::hertz;
        c.young_pa = 100.0 * stiffness;
      }
      dem::validate(c);
      const double weight = dem::mean_grain_mass_kg(c) * dem::kLunarG_m_s2;
      EXPECT_NEAR(dem::pull_off_mean_n(c) / (3.0 * weight), 1.0, 1e-9);
      EXPECT_NEAR(dem::bond_number(c, dem::kLunarG_m_s2), 3.0, 3e-9);
      EXPECT_NEAR(dem::bond_number(c, 9.81), 3.0 * 1.62 / 9.81, 1e-8);
      // A mean grain hung under a frozen mean grain parts at lunar gravity x 3 within 2 %.
      dem::ContactModel law = dem::case_contact_law(c, c.friction);
      const double g_star = 3.0 * dem::kLunarG_m_s2;
      ASSERT_DOUBLE_EQ(c.diameter_m, kD);
      const double g = detach_gravity(law, true, 0.9 * g_star, 1.1 * g_star, law.hertz ? 1.0 : 0.2);
      std::printf("%s, stiffness %g: parted at %.5f x the set pull-off's gravity\n",
                  dem::to_string(model), stiffness, g / g_star);
      EXPECT_NEAR(g / g_star, 1.0, 0.02) << dem::to_string(model) << " " << stiffness;
    }
  }
  dem::CaseConfig none = dem::default_case("fig8");
  EXPECT_TRUE(std::isnan(dem::bond_number(none, 9.81)));
  EXPECT_EQ(dem::pull_off_mean_n(none), 0.0);
}

namespace {

// A grain at rest against a frozen grain (no gravity, no damping) is pushed off along the line
// of centres at v0; returns the kinetic energy lost by the time it is out of the law's range.
// The step resolves both the contact (t_c / 250) and the passage over `scale_m` (1/2000 of it).
double adhesion_work_measured(const dem::ContactModel& law, double overlap0, double v0,
                              double scale_m) {
  dem::System s;
  s.prm.pair = law;
  s.prm.wall = law;
  const double m = grain_mass();
  const double k_eff = law.hertz ? 2.0 * law.hertz_model.young_eff * std::sqrt(kR * 1e-6) : kK;
  s.prm.dt_s = std::min(std::numbers::pi * std::sqrt(m / k_eff) / 250.0, scale_m / v0 / 2000.0);
  s.prm.skin_m = 0.25 * kD;
  s.prm.bounds = dem::Bounds{{-0.01, -0.01, -0.01}, {0.01, 0.01, 0.02}};
  s.gravity = dem::GravityProfile::constant({0, 0, 0});
  s.p.add(0, 0, 0, kR, kRho);
  s.p.freeze(0);
  s.p.add(0, 0, kD - overlap0, kR, kRho);
  s.p.vz[1] = v0;
  s.setup();
  const double out = kD + law.cohesion.range_m() + 1e-6;
  for (long k = 0; k < 20000000; ++k) {
    s.step();
    const std::size_t i = s.p.inv_m[0] > 0.0 ? 0 : 1;
    if (s.p.z[i] > out) return 0.5 * m * (v0 * v0 - s.p.vz[i] * s.p.vz[i]);
  }
  return -1.0;
}

// Simpson's rule for f over [a, b] in n (even) parts.
double simpson(const std::function<double(double)>& f, double a, double b, int n) {
  const double h = (b - a) / n;
  double sum = f(a) + f(b);
  for (int k = 1; k < n; ++k) sum += (k % 2 == 1 ? 4.0 : 2.0) * f(a + k * h);
  return sum * h / 3.0;
}

}  // namespace

TEST(CohesionWork, PullingTwoGrainsApartCostsTheLawsWorkOfAdhesion) {
  const double r_eff = 0.5 * kR;
  {  // vdW: from rest at zero load (k_n d0 = F(s_min)) to the cut-off.
    const double a_h = 3e-10, s_min = 1e-5, s_cut = 1e-4;  // a pull-off of ~10 weights at 1 g
    const dem::ContactModel law = linear_vdw(1.0, a_h, s_min, s_cut);
    const double f_max = a_h * r_eff / (6.0 * s_min * s_min);
    const double d0 = f_max / kK;
    // W = int_0^d0 (F_max - k_n d) dd + F_max s_min + A R*/6 (1/s_min - 1/s_cut).
    const double w = f_max * d0 - 0.5 * kK * d0 * d0 + f_max * s_min +
                     a_h * r_eff / 6.0 * (1.0 / s_min - 1.0 / s_cut);
    const double v0 = std::sqrt(2.0 * 2.0 * w / grain_mass());  // twice the work as energy
    const double measured = adhesion_work_measured(law, d0, v0, s_min);
    std::printf("vdw: work of adhesion %.5g J, measured %.5g J\n", w, measured);
    EXPECT_NEAR(measured / w, 1.0, 0.01);
  }
  {  // SJKR on Hertz: from rest at zero load (k_c A(d0) = F_Hertz(d0)) to first touch.
    const double k_c = 3e4;
    const dem::ContactModel law = hertz_sjkr(1.0, k_c);
    auto net = [&](double d) {  // attraction less the Hertz spring, from the geometry
      return k_c * area_geometric(kR, kR, d) -
             4.0 / 3.0 * law.hertz_model.young_eff * std::sqrt(r_eff) * d * std::sqrt(d);
    };
    const dem::PullOff po = dem::pull_off(law, kR, kR);
    double lo = po.overlap_m, hi = kR;  // the stable zero of net, past its peak
    for (int it = 0; it < 200; ++it) (net(0.5 * (lo + hi)) > 0.0 ? lo : hi) = 0.5 * (lo + hi);
    const double d0 = lo;
    const double w = simpson(net, 0.0, d0, 20000);
    const double v0 = std::sqrt(2.0 * 2.0 * w / grain_mass());
    const double measured = adhesion_work_measured(law, d0, v0, d0);
    std::printf("sjkr: rest overlap %.4g m, work of adhesion %.5g J, measured %.5g J\n", d0, w,
                measured);
    EXPECT_NEAR(measured / w, 1.0, 0.01);
  }
}

TEST(CohesionWork, AnElasticPairBroughtTogetherAndPulledApartKeepsItsEnergy) {
  // No damping and a force of the separation alone: what the approach gains the parting gives
  // back (no hysteresis in either law).
  const double a_h = 3e-10, s_min = 1e-5, s_cut = 1e-4;
  const dem::ContactModel law = linear_vdw(1.0, a_h, s_min, s_cut);
  dem::System s;
  s.prm.pair = law;
  s.prm.wall = law;
  s.prm.dt_s = std::numbers::pi * std::sqrt(grain_mass() / kK) / 250.0;
  s.prm.skin_m = 0.25 * kD;
  s.prm.bounds = dem::Bounds{{-0.01, -0.01, -0.01}, {0.01, 0.01, 0.02}};
  s.gravity = dem::GravityProfile::constant({0, 0, 0});
  s.p.add(0, 0, 0, kR, kRho);
  s.p.freeze(0);
  const double start = kD + s_cut + 2e-5;
  s.p.add(0, 0, start, kR, kRho);
  const double v_in = 0.2;  // KE ~10 x the work of adhesion: it parts again
  s.p.vz[1] = -v_in;
  s.setup();
  double v_out = 0.0, closest = start;
  for (long k = 0; k < 2000000; ++k) {
    s.step();
    const std::size_t i = s.p.inv_m[0] > 0.0 ? 0 : 1;
    closest = std::min(closest, s.p.z[i]);
    if (s.p.z[i] > start && s.p.vz[i] > 0.0) {
      v_out = s.p.vz[i];
      break;
    }
  }
  EXPECT_LT(closest, kD);  // it touched
  EXPECT_NEAR(v_out / v_in, 1.0, 1e-3);
}

namespace {

// A column of 3 x 3 x 14 grains (diameter kD, 2 % jitter) on a rough floor, released
// under 1 g with soft springs for 0.3 s; returns tan of the heap's slope: the height of the 95th
// percentile grain over the radius holding 95 % of the grains (both from the column's axis).
double heap_slope(double bond) {
  const double g = 9.81, k = 1e3;
  dem::System s;
  dem::ContactModel law;
  law.linear = dem::NormalLinear{k, k, dem::damping_ratio_from_restitution(0.3)};
  law.tangential.mu = 0.5;
  law.rolling.mu_r = 0.1;
  if (bond > 0.0) {
    law.cohesion.law = dem::CohesionLaw::vdw;
    law.cohesion.cutoff_m = 1e-5;
    dem::set_cohesion_for_pull_off(law, kR, kR, bond * grain_mass() * g);
  }
  s.prm.pair = law;
  s.prm.wall = law;
  s.prm.wall.tangential.mu = 0.8;
  s.prm.dt_s = std::numbers::pi * std::sqrt(grain_mass() / k) / 25.0;
  s.prm.skin_m = 0.25 * kD;
  s.prm.bounds = dem::Bounds{{-0.03, -0.03, -0.001}, {0.03, 0.03, 0.03}};
  s.gravity = dem::GravityProfile::constant({0, 0, -g});
  s.walls.push_back(dem::Wall::plane("floor", {0, 0, 0}, {0, 0, 1}));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> jitter(-0.01 * kD, 0.01 * kD);
  const int n_x = 3, layers = 14;
  for (int l = 0; l < layers; ++l) {
    for (int a = 0; a < n_x; ++a) {
      for (int b = 0; b < n_x; ++b) {
        s.p.add((a - 1.0) * 1.02 * kD + jitter(rng), (b - 1.0) * 1.02 * kD + jitter(rng),
                kR + l * 1.02 * kD + 0.01 * kD, kR, kRho);
      }
    }
  }
  s.setup();
  const auto steps = static_cast<long>(0.3 / s.prm.dt_s);
  for (long k2 = 0; k2 < steps; ++k2) s.step();
  std::vector<double> h, rad;
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    h.push_back(s.p.z[i] + kR);
    rad.push_back(std::hypot(s.p.x[i], s.p.y[i]) + kR);
  }
  std::sort(h.begin(), h.end());
  std::sort(rad.begin(), rad.end());
  const std::size_t q = h.size() * 95 / 100;
  return h[q] / rad[q];
}

}  // namespace

TEST(CohesionHeap, ACohesiveHeapStandsSteeperThanADryOneAndSteeperAsBoGrows) {
  const double dry = heap_slope(0.0), some = heap_slope(3.0), strong = heap_slope(30.0);
  std::printf("heap slope (tan): Bo 0: %.3f, Bo 3: %.3f, Bo 30: %.3f\n", dry, some, strong);
  EXPECT_GT(some, 1.1 * dry);
  EXPECT_GT(strong, 1.1 * some);
}

TEST(CohesionCase, TheModelIsReadByNameTheOldConstantIsRefusedAndTheFieldsRoundTrip) {
  dem::CaseConfig c = dem::default_case("fig8");
  dem::set_field(c, "cohesion_model", "vdw");
  dem::set_field(c, "bond_lunar", "4");
  dem::set_field(c, "vdw_cutoff_m", "1e-5");
  EXPECT_EQ(c.cohesion_model, dem::CohesionModel::vdw);
  dem::validate(c);
  EXPECT_THROW(dem::set_field(c, "cohesion_model", "glue"), dem::ConfigError);
  EXPECT_EQ(c.cohesion_model, dem::CohesionModel::vdw);  // a refused value changes nothing
  // cohesion_n: 0 (old files and checkpoints) is accepted and means nothing; any other value
  // is refused, naming what replaces it.
  dem::set_field(c, "cohesion_n", "0");
  try {
    dem::set_field(c, "cohesion_n", "2e-6");
    ADD_FAILURE() << "cohesion_n accepted";
  } catch (const dem::ConfigError& e) {
    EXPECT_EQ(e.field(), "cohesion_n");
    EXPECT_NE(std::string(e.what()).find("cohesion_model"), std::string::npos) << e.what();
  }
  const dem::CaseConfig back = dem::config_from_text(dem::config_to_text(c));
  EXPECT_EQ(back.cohesion_model, dem::CohesionModel::vdw);
  EXPECT_EQ(back.bond_lunar, 4.0);
  EXPECT_EQ(back.vdw_cutoff_m, 1e-5);
  EXPECT_NE(dem::config_to_json(c).find("\"cohesion_model\":\"vdw\""), std::string::npos);
  // The strength is given once: bond_lunar or the law's own constant.
  c.hamaker_j = 1e-19;
  EXPECT_THROW(dem::validate(c), dem::ConfigError);
  c.bond_lunar = 0.0;
  dem::validate(c);
  c.cohesion_model = dem::CohesionModel::sjkr;  // SJKR: Hertz only, and its own constant
  c.hamaker_j = 0.0;
  c.vdw_cutoff_m = 0.0;
  c.cohesion_energy_density_j_m3 = 1e4;
  EXPECT_THROW(dem::validate(c), dem::ConfigError);
  c.contact = dem::ContactLaw::hertz;
  dem::validate(c);
}
