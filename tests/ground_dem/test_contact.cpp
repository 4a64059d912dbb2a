// Contact laws on tiny hand-solvable cases: head-on pairs, a grain on an incline, a rolling
// grain stopped by rolling resistance (ground_dem engine, System driven directly).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <vector>

#include <omp.h>

#include "dosekit/dem/engine/contact/normal_linear.hpp"
#include "dosekit/dem/engine/system.hpp"

namespace dem = dosekit::dem;

namespace {

constexpr double kD = 1.0e-3;    // grain diameter (m)
constexpr double kRho = 2900.0;  // Table 1 density
constexpr double kK = 1.0e4;     // default coarse-grained stiffness (N/m)

dem::ContactModel linear_law(double e, double mu, double mu_r = 0.0) {
  dem::ContactModel m;
  m.linear = dem::NormalLinear{kK, kK, dem::damping_ratio_from_restitution(e)};
  m.tangential.mu = mu;
  m.rolling.mu_r = mu_r;
  return m;
}

double grain_mass() {
  return kRho * std::numbers::pi / 6.0 * kD * kD * kD;
}
// t_c of a grain-wall contact and the default step t_c / 25.
double default_dt() {
  return std::numbers::pi * std::sqrt(grain_mass() / kK) / 25.0;
}

dem::System make_system(const dem::ContactModel& law, dem::Vec3 g) {
  dem::System s;
  s.prm.pair = law;
  s.prm.wall = law;
  s.prm.dt_s = default_dt();
  s.prm.skin_m = 0.25 * kD;
  s.prm.bounds = dem::Bounds{{-0.02, -0.02, -0.02}, {0.02, 0.02, 0.02}};
  s.gravity = dem::GravityProfile::constant(g);
  return s;
}

struct HeadOn {
  double v_after_rel;  // separation speed / approach speed
  double energy_rel;   // (KE_after - KE_before) / KE_before
};

HeadOn collide(double e, double dt_factor) {
  dem::System s = make_system(linear_law(e, 0.6), {0, 0, 0});
  s.prm.dt_s *= dt_factor;
  const double v = 0.1;
  s.p.add(-0.6 * kD, 0, 0, 0.5 * kD, kRho);
  s.p.add(0.6 * kD, 0, 0, 0.5 * kD, kRho);
  s.p.vx[0] = v;
  s.p.vx[1] = -v;
  s.setup();
  const double ke0 = s.kinetic_energy();
  // Until the grains have met and separated again by 0.1 mm.
  for (int k = 0; k < 2000000; ++k) {
    s.step();
    const double gap = std::abs(s.p.x[1] - s.p.x[0]) - kD;
    if (gap > 1e-4 && (s.p.vx[1] - s.p.vx[0]) * (s.p.x[1] - s.p.x[0]) > 0) break;
  }
  const double v_rel = std::abs(s.p.vx[1] - s.p.vx[0]);
  return {v_rel / (2.0 * v), (s.kinetic_energy() - ke0) / ke0};
}

}  // namespace

TEST(ContactLinear, DampingRatioIsZeroForElasticAndGrowsAsRestitutionFalls) {
  EXPECT_EQ(dem::damping_ratio_from_restitution(1.0), 0.0);
  // beta(e) = -ln e / sqrt(pi^2 + ln^2 e): e = exp(-pi) gives 1/sqrt(2).
  EXPECT_NEAR(dem::damping_ratio_from_restitution(std::exp(-std::numbers::pi)),
              1.0 / std::sqrt(2.0), 1e-15);
  EXPECT_GT(dem::damping_ratio_from_restitution(0.3), dem::damping_ratio_from_restitution(0.7));
}

TEST(ContactHeadOn, MeasuredRestitutionEqualsTheSetValueWithinOnePercent) {
  // The dashpot force jumps at first touch, so the contact-onset phase within a step gives an
  // O(beta omega dt) error: up to ~2.5 % at the default step (t_c/25) for e = 0.3, and inside
  // 1 % for every e from t_c/250 (dt factor 0.1). Both are checked; the table of measured
  // errors is in docs/ground_dem.md.
  for (double e : {0.3, 0.5, 0.7, 0.9}) {
    const HeadOn fine = collide(e, 0.1);
    EXPECT_NEAR(fine.v_after_rel / e, 1.0, 0.01) << "e = " << e << " measured " << fine.v_after_rel;
    const HeadOn coarse = collide(e, 1.0);
    EXPECT_NEAR(coarse.v_after_rel / e, 1.0, 0.03)
        << "e = " << e << " measured " << coarse.v_after_rel;
    std::printf("e = %.1f: measured %.5f at t_c/25, %.5f at t_c/250\n", e, coarse.v_after_rel,
                fine.v_after_rel);
  }
}

TEST(ContactHeadOn, ElasticCollisionConservesEnergyToOnePartPerMillion) {
  // At the default step (t_c/25) velocity Verlet conserves the energy over a contact to
  // ~1e-3; resolving the contact with 1000 steps brings it below 1e-6 (second order).
  const HeadOn coarse = collide(1.0, 1.0);
  const HeadOn fine = collide(1.0, 0.025);
  EXPECT_LT(std::abs(fine.energy_rel), 1e-6) << "fine " << fine.energy_rel;
  EXPECT_LT(std::abs(coarse.energy_rel), 5e-3) << "coarse " << coarse.energy_rel;
  EXPECT_NEAR(fine.v_after_rel, 1.0, 1e-6);
}

namespace {

struct InclineRun {
  double slide_m;     // distance along the slope after t_run
  double accel_m_s2;  // fitted from the last half
};

// A grain on a plane inclined at theta about y (downhill = +x' direction).
InclineRun incline(double theta, double mu, bool rotation, double t_run) {
  const double g = 9.81;
  dem::System s = make_system(linear_law(0.5, mu), {0, 0, -g});
  const dem::Vec3 n{-std::sin(theta), 0.0, std::cos(theta)};
  s.walls.push_back(dem::Wall::plane("incline", {0, 0, 0}, n));
  const double m = grain_mass();
  const double delta = m * g * std::cos(theta) / kK;  // static normal overlap
  const double r = 0.5 * kD;
  s.p.add((r - delta) * n.x, 0, (r - delta) * n.z, r, kRho);
  if (!rotation) s.p.inv_i[0] = 0.0;
  s.setup();
  const dem::Vec3 down{std::cos(theta), 0.0, std::sin(theta)};  // along the slope, downhill
  auto along = [&] { return -(s.p.x[0] * down.x + s.p.z[0] * down.z); };
  const double x0 = along();
  const auto steps = static_cast<int>(t_run / s.prm.dt_s);
  double s_half = 0.0, t_half = 0.0;
  for (int k = 0; k < steps; ++k) {
    s.step();
    if (k == steps / 2) {
      s_half = along() - x0;
      t_half = s.t_s;
    }
  }
  const double s_end = along() - x0;
  // s(t) = a t^2 / 2 from rest: a from the two samples (insensitive to the initial transient).
  const double a = 2.0 * (s_end - s_half) / (s.t_s * s.t_s - t_half * t_half);
  return {s_end, a};
}

}  // namespace

TEST(ContactIncline, LockedGrainSticksBelowTanThetaEqualsMu) {
  const double mu = 0.5;
  const double theta = std::atan(0.9 * mu);
  const InclineRun r = incline(theta, mu, false, 0.05);
  // Only the tangential spring's elastic creep: far below a grain diameter.
  EXPECT_LT(std::abs(r.slide_m), 1e-3 * kD) << r.slide_m;
}

TEST(ContactIncline, LockedGrainSlidesAboveTanThetaEqualsMuAtCoulombAcceleration) {
  const double mu = 0.5, g = 9.81;
  const double theta = std::atan(1.2 * mu);
  const InclineRun r = incline(theta, mu, false, 0.05);
  const double a_expected = g * (std::sin(theta) - mu * std::cos(theta));
  EXPECT_NEAR(r.accel_m_s2 / a_expected, 1.0, 0.01) << r.accel_m_s2;
}

TEST(ContactIncline, FreeGrainRollsWithoutSlipAtFiveSeventhsGSinTheta) {
  const double mu = 0.5, g = 9.81;
  const double theta = std::atan(0.9 * mu);  // sticks if locked, rolls if free
  const InclineRun r = incline(theta, mu, true, 0.05);
  EXPECT_NEAR(r.accel_m_s2 / (5.0 / 7.0 * g * std::sin(theta)), 1.0, 0.01) << r.accel_m_s2;
}

TEST(ContactRolling, RollingResistanceStopsARollingGrainAtThePredictedDistance) {
  const double g = 9.81, mu_r = 0.1, v0 = 0.05, r = 0.5 * kD;
  dem::System s = make_system(linear_law(0.5, 0.6, mu_r), {0, 0, -g});
  s.walls.push_back(dem::Wall::plane("floor", {0, 0, 0}, {0, 0, 1}));
  const double delta = grain_mass() * g / kK;
  s.p.add(0, 0, r - delta, r, kRho);
  s.p.vx[0] = v0;
  s.p.wy[0] = v0 / r;  // rolling without slip along +x
  s.setup();
  double x_stop = -1.0;
  for (int k = 0; k < 400000; ++k) {
    s.step();
    if (s.p.vx[0] <= 0.0) {
      x_stop = s.p.x[0];
      break;
    }
  }
  // Constant resisting torque mu_r r m g: a = mu_r g / (1 + I/(m r^2)) = mu_r g / 1.4.
  const double expected = v0 * v0 / (2.0 * mu_r * g / 1.4);
  ASSERT_GT(x_stop, 0.0) << "grain never stopped";
  EXPECT_NEAR(x_stop / expected, 1.0, 0.02) << x_stop << " vs " << expected;
  // Without rolling resistance the same grain keeps rolling.
  dem::System free = make_system(linear_law(0.5, 0.6, 0.0), {0, 0, -g});
  free.walls = s.walls;
  free.p.add(0, 0, r - delta, r, kRho);
  free.p.vx[0] = v0;
  free.p.wy[0] = v0 / r;
  free.setup();
  for (int k = 0; k < 100000; ++k) free.step();
  EXPECT_NEAR(free.p.vx[0], v0, 1e-3 * v0);
}

TEST(ContactFrozen, GrainBouncesOffAFrozenGrainAsOffAnInfinitelyHeavyOne) {
  // A frozen grain (the chute's rough base, LAMMPS `fix freeze`) stays put, and the contact
  // uses m* = m of the moving grain: the restitution is the set value and the contact lasts
  // pi sqrt(m / k), as against a wall.
  for (double e : {0.5, 0.9}) {
    dem::System s = make_system(linear_law(e, 0.6), {0, 0, 0});
    s.prm.dt_s *= 0.1;
    const double v = 0.1;
    s.p.add(-0.6 * kD, 0, 0, 0.5 * kD, kRho);
    s.p.add(0.6 * kD, 0, 0, 0.5 * kD, kRho);
    s.p.freeze(1);
    s.p.vx[0] = v;
    s.setup();
    double t_on = -1.0, t_off = -1.0;
    for (int k = 0; k < 2000000 && t_off < 0.0; ++k) {
      s.step();
      const std::size_t a = s.p.id[0] == 0 ? 0 : 1;  // rebuilds may reorder the two
      const double gap = std::abs(s.p.x[1] - s.p.x[0]) - kD;
      if (gap < 0.0 && t_on < 0.0) t_on = s.t_s;
      if (gap >= 0.0 && t_on >= 0.0) t_off = s.t_s;
      ASSERT_EQ(s.p.x[1 - a], 0.6 * kD);  // the frozen grain never moves
    }
    ASSERT_GT(t_off, 0.0);
    const std::size_t a = s.p.id[0] == 0 ? 0 : 1;
    EXPECT_NEAR(-s.p.vx[a] / v / e, 1.0, 0.01) << "e = " << e;
    const double beta = dem::damping_ratio_from_restitution(e);
    const double t_c =
        std::numbers::pi * std::sqrt(grain_mass() / kK) / std::sqrt(1.0 - beta * beta);
    EXPECT_NEAR((t_off - t_on) / t_c, 1.0, 0.01) << "e = " << e;
  }
}

TEST(ContactPeriodic, GrainsMeetThroughBothPeriodicBoundaries) {
  // Two grains either side of the corner of a cell periodic along x and y, heading for each
  // other through the boundary: they collide as images (elastic: velocities swap) and end up
  // wrapped into the cell. A tenth of the default step keeps the energy error below 1e-4.
  dem::System s = make_system(linear_law(1.0, 0.0), {0, 0, 0});
  s.prm.dt_s *= 0.1;
  const double L = 10.0 * kD;
  s.prm.periodic.x = dem::PeriodicAxis{true, 0.0, L};
  s.prm.periodic.y = dem::PeriodicAxis{true, 0.0, L};
  s.prm.bounds = dem::Bounds{{0, 0, -0.005}, {L, L, 0.005}};
  const double c = 0.6 * kD / std::sqrt(2.0);  // 0.6 d from the corner along the diagonal
  s.p.add(L - c, L - c, 0, 0.5 * kD, kRho);
  s.p.add(c, c, 0, 0.5 * kD, kRho);
  const double v = 0.05;
  s.p.vx[0] = s.p.vy[0] = v;
  s.p.vx[1] = s.p.vy[1] = -v;
  s.setup();
  const double ke0 = s.kinetic_energy();
  const auto steps = static_cast<int>(2.0 * kD / v / s.prm.dt_s);
  for (int k = 0; k < steps; ++k) s.step();
  for (std::size_t i = 0; i < 2; ++i) {
    const double sign = s.p.id[i] == 0 ? -1.0 : 1.0;  // bounced back
    EXPECT_NEAR(s.p.vx[i], sign * v, 1e-3 * v) << "grain " << s.p.id[i];
    EXPECT_NEAR(s.p.vy[i], sign * v, 1e-3 * v) << "grain " << s.p.id[i];
  }
  EXPECT_NEAR(s.kinetic_energy() / ke0, 1.0, 1e-4);
  s.rebuild();  // wraps the coordinates into the cell
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_GE(s.p.x[i], 0.0);
    EXPECT_LT(s.p.x[i], L);
    EXPECT_GE(s.p.y[i], 0.0);
    EXPECT_LT(s.p.y[i], L);
  }
}

// The step lists the grains that left the domain (System::exits): through the outlet height,
// past a side that is not periodic, above the top; not past a periodic side; in index order,
// the same on 1 and 2 threads; nothing while prm.watch_exits is off. It deactivates them.
TEST(System, ExitsAreTheGrainsThroughTheOutletOrOutOfTheBox) {
  for (int threads : {1, 2}) {
    dem::System s = make_system(linear_law(0.5, 0.6), {0, 0, 0});
    s.prm.threads = threads;
    const double lo = -0.02, hi = 0.02, exit_z = -0.015, near = 2.0e-6, v = 10.0;
    s.prm.periodic.y = dem::PeriodicAxis{true, lo, hi};
    s.prm.exit_z_m = exit_z;
    s.p.add(0, 0, 0, 0.5 * kD, kRho);                     // 0: stays
    s.p.add(0, 0.005, exit_z + near, 0.5 * kD, kRho);     // 1: down through the outlet
    s.p.add(hi - near, -0.005, 0, 0.5 * kD, kRho);        // 2: out past the side x = hi
    s.p.add(-0.005, hi - near, 0.005, 0.5 * kD, kRho);    // 3: past y = hi, periodic: stays
    s.p.add(0.005, 0.005, hi - near, 0.5 * kD, kRho);     // 4: out over the top
    s.p.add(0.01, -0.01, exit_z + 2e-3, 0.5 * kD, kRho);  // 5: above the outlet: stays
    s.p.vz[1] = -v;
    s.p.vx[2] = v;
    s.p.vy[3] = v;
    s.p.vz[4] = v;
    s.setup();
    s.step();
    EXPECT_TRUE(s.exits().empty()) << "watch_exits off";
    s.prm.watch_exits = true;
    s.step();
    std::vector<std::uint32_t> ids;
    for (std::size_t k = 0; k < s.exits().size(); ++k) {
      if (k > 0) {
        EXPECT_LT(s.exits()[k - 1], s.exits()[k]) << "index order";
      }
      ids.push_back(s.p.id[s.exits()[k]]);
    }
    std::sort(ids.begin(), ids.end());
    EXPECT_EQ(ids, (std::vector<std::uint32_t>{1, 2, 4})) << threads << " threads";
    for (std::size_t i = 0; i < s.p.size(); ++i) {  // the step deactivated those, only those
      const bool left = std::count(ids.begin(), ids.end(), s.p.id[i]) > 0;
      EXPECT_EQ(s.p.active[i], left ? 0 : 1) << "grain " << s.p.id[i];
    }
  }
}

namespace {

// The forces of a random, overlapping cloud of grains (periodic along y) summed pair by pair
// with ContactModel::eval, as a reference for the pair pass's batches, flat walk and scatter.
struct Reference {
  std::vector<dem::Vec3> f, t;
};
Reference brute_force(const dem::System& s, dem::Vec3 g) {
  const dem::Particles& p = s.p;
  const std::size_t n = p.size();
  Reference ref{std::vector<dem::Vec3>(n), std::vector<dem::Vec3>(n)};
  const double Ly = s.prm.periodic.y.length();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      dem::Vec3 d{p.x[i] - p.x[j], dem::min_image(p.y[i] - p.y[j], Ly), p.z[i] - p.z[j]};
      const double r_sum = p.r[i] + p.r[j];
      const double d2 = dem::dot(d, d);
      if (!(d2 < r_sum * r_sum)) continue;
      const double dist = std::sqrt(d2);
      const double m_eff = p.m[i] * p.m[j] / (p.m[i] + p.m[j]);
      dem::ContactHistory h{};
      const dem::ContactOut o =
          s.prm.pair.eval((1.0 / dist) * d, r_sum - dist, p.r[i], p.r[j], m_eff, 0.0,
                          dem::Vec3{p.vx[i] - p.vx[j], p.vy[i] - p.vy[j], p.vz[i] - p.vz[j]},
                          dem::Vec3{p.wx[i], p.wy[i], p.wz[i]},
                          dem::Vec3{p.wx[j], p.wy[j], p.wz[j]}, s.prm.dt_s, h);
      ref.f[i] = ref.f[i] + o.f;
      ref.t[i] = ref.t[i] + o.t_i;
      ref.f[j] = ref.f[j] - o.f;
      ref.t[j] = ref.t[j] + o.t_j;
    }
  }
  for (std::size_t i = 0; i < n; ++i) ref.f[i] = ref.f[i] + p.m[i] * g;
  return ref;
}

dem::System overlapping_cloud(int threads, bool moving) {
  const dem::Vec3 g{0, 0, -9.81};
  dem::System s = make_system(linear_law(0.5, 0.6), g);
  s.prm.threads = threads;
  const double half = 0.004;  // a 8 mm box: 600 grains of ~1 mm overlap everywhere
  s.prm.periodic.y = dem::PeriodicAxis{true, -half, half};
  std::uint64_t state = 12345;
  auto uniform = [&](double lo, double hi) {  // a fixed LCG: the same cloud everywhere
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * static_cast<double>(state >> 11) / 9007199254740992.0;
  };
  for (int k = 0; k < 600; ++k) {
    s.p.add(uniform(-half, half), uniform(-half, half), uniform(-half, half),
            0.5 * kD * uniform(0.8, 1.2), kRho);
    if (moving) {
      const std::size_t i = s.p.size() - 1;
      s.p.vx[i] = uniform(-0.1, 0.1);
      s.p.vy[i] = uniform(-0.1, 0.1);
      s.p.vz[i] = uniform(-0.1, 0.1);
      s.p.wx[i] = uniform(-100, 100);
      s.p.wy[i] = uniform(-100, 100);
      s.p.wz[i] = uniform(-100, 100);
    }
  }
  return s;
}

// Largest |a - b| over all grains and components, relative to the largest |b|.
double worst_rel(const std::vector<double>& ax, const std::vector<double>& ay,
                 const std::vector<double>& az, const std::vector<dem::Vec3>& b) {
  double diff = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < b.size(); ++i) {
    diff = std::max(
        {diff, std::abs(ax[i] - b[i].x), std::abs(ay[i] - b[i].y), std::abs(az[i] - b[i].z)});
    scale = std::max({scale, std::abs(b[i].x), std::abs(b[i].y), std::abs(b[i].z)});
  }
  return diff / scale;
}

}  // namespace

TEST(System, PairPassForcesEqualThePairByPairSumOfTheContactLaw) {
  for (int threads : {1, 2}) {
    dem::System s = overlapping_cloud(threads, true);
    s.setup();  // builds the lists (re-sorting the grains), then the forces at rest in time
    std::size_t contacts = 0;
    for (std::uint8_t c : s.nl.touching) contacts += c;
    ASSERT_GT(contacts, 1000U) << "a dense cloud";
    const Reference ref = brute_force(s, {0, 0, -9.81});
    EXPECT_LT(worst_rel(s.p.fx, s.p.fy, s.p.fz, ref.f), 1e-12) << threads << " threads";
    EXPECT_LT(worst_rel(s.p.tx, s.p.ty, s.p.tz, ref.t), 1e-12) << threads << " threads";
  }
}

TEST(System, ASecondForcePassStartsFromZeroSums) {
  // At rest the springs stay zero, so forces from the same positions must come out the same
  // again: sums carried over from the first pass would double them.
  for (int threads : {1, 2}) {
    dem::System s = overlapping_cloud(threads, false);
    s.setup();
    const std::vector<double> fz1 = s.p.fz, tx1 = s.p.tx;
    s.setup();  // the same grains and lists: a second pass over them
    EXPECT_EQ(s.p.fz, fz1) << threads << " threads";
    EXPECT_EQ(s.p.tx, tx1) << threads << " threads";
    const Reference ref = brute_force(s, {0, 0, -9.81});
    EXPECT_LT(worst_rel(s.p.fx, s.p.fy, s.p.fz, ref.f), 1e-12) << threads << " threads";
  }
}

TEST(System, ACaseForTwoThreadsGivesTheSameBitsInsideAnotherParallelRegion) {
  // With nested regions off, a System set for 2 threads that steps inside an outer region
  // gets a team of 1: the pair pass then takes equal parts of one (all its grains), and pass 2
  // must be told, or it would read the reactions of grains near the planned edge from slots
  // nobody wrote. Each outer thread runs its own copy; all must match the plain 2-thread run.
  constexpr int kSteps = 20;
  dem::System plain = overlapping_cloud(2, true);
  plain.setup();
  for (int k = 0; k < kSteps; ++k) plain.step();
  const int levels = omp_get_max_active_levels();
  omp_set_max_active_levels(1);
  std::vector<dem::System> nested(2, overlapping_cloud(2, true));
#pragma omp parallel for num_threads(2)
  for (int c = 0; c < 2; ++c) {
    nested[static_cast<std::size_t>(c)].setup();
    for (int k = 0; k < kSteps; ++k) nested[static_cast<std::size_t>(c)].step();
  }
  omp_set_max_active_levels(levels);
  for (const dem::System& s : nested) {
    EXPECT_EQ(s.p.x, plain.p.x);
    EXPECT_EQ(s.p.vz, plain.p.vz);
    EXPECT_EQ(s.p.fz, plain.p.fz);
    EXPECT_EQ(s.p.tx, plain.p.tx);
  }
  // And once out of it, the same System goes on as on 2 threads (weighed afresh).
  for (int k = 0; k < kSteps; ++k) plain.step(), nested[0].step();
  EXPECT_EQ(nested[0].p.x, plain.p.x);
  EXPECT_EQ(nested[0].p.fz, plain.p.fz);
}

TEST(System, AStepWithItsIntegrationInTheForcePassGivesTheSameBitsAsOneWithoutIt) {
  // The force pass works out where the next drift puts every grain, and so whether the next
  // step needs new lists; a step that does not drifts in its force pass. The prediction must
  // be exact: one that came out too small would skip a rebuild (other bits), too large would
  // run the step apart (fewer steps fused than counted here). With grains leaving (the step
  // deactivates them) and a caller's rebuild() after changing velocities. (One thread runs
  // every step apart.)
  for (int threads : {1, 2, 3}) {
    dem::System fused = overlapping_cloud(threads, true);
    fused.prm.exit_z_m = -0.003;  // the cloud's lowest grains, then those that fall
    dem::System apart = fused;
    apart.prm.fused_steps = false;
    fused.setup();
    apart.setup();
    std::size_t left = 0;
    std::uint64_t outside_rebuilds = 0;
    for (int k = 0; k < 600; ++k) {
      if (k == 100) fused.prm.watch_exits = apart.prm.watch_exits = true;
      if (k == 300) {  // the caller changes grains between steps: then rebuild()
        for (dem::System* s : {&fused, &apart}) {
          for (std::size_t i = 0; i < s->p.size(); i += 7) s->p.vz[i] += 0.5;
          s->rebuild();
        }
        ++outside_rebuilds;
      }
      fused.step();
      apart.step();
      ASSERT_EQ(fused.exits(), apart.exits()) << threads << " threads, step " << k;
      for (const std::uint32_t i : fused.exits()) {
        EXPECT_EQ(fused.p.active[i], 0) << "the step deactivates the grains that left";
      }
      left += fused.exits().size();
    }
    EXPECT_EQ(fused.p.x, apart.p.x) << threads << " threads";
    EXPECT_EQ(fused.p.vz, apart.p.vz) << threads << " threads";
    EXPECT_EQ(fused.p.wx, apart.p.wx) << threads << " threads";
    EXPECT_EQ(fused.p.fz, apart.p.fz) << threads << " threads";
    EXPECT_EQ(fused.p.active, apart.p.active) << threads << " threads";
    EXPECT_EQ(fused.nl.xi.size(), apart.nl.xi.size()) << threads << " threads";
    EXPECT_EQ(fused.rebuilds, apart.rebuilds) << threads << " threads";
    ASSERT_GE(fused.rebuilds, 4U) << "lists rebuilt by the steps";
    EXPECT_GT(left, 20U) << "grains left";
    // Apart: the first step after setup() and after each rebuild() outside a step, and each
    // step that rebuilt (every rebuild but setup's and the caller's).
    const std::uint64_t in_steps = fused.rebuilds - 1 - outside_rebuilds;
    const std::uint64_t apart_steps = 1 + outside_rebuilds + in_steps;
    EXPECT_EQ(fused.steps_fused, threads > 1 ? fused.steps - apart_steps : 0U) << threads;
    EXPECT_EQ(apart.steps_fused, 0U);
  }
}
