// The batch kernels of the contact law (contact_batch.hpp) against ContactModel::eval, contact
// by contact, bit for bit: every kernel this CPU runs, on contacts that stick, slide, start
// with no spring, carry a spring along the normal (nothing left after the projection), for the
// default law, the chute's law (no tangential dashpot), k_t != k_n; the generic kernel also
// for Hertz, rolling resistance and the cohesion laws.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "dosekit/dem/engine/contact/contact_batch.hpp"

namespace dem = dosekit::dem;

namespace {

dem::ContactModel linear_law(double k_t_over_k_n, bool tangential_damping) {
  dem::ContactModel m;
  m.linear.k_n = 1e4;
  m.linear.k_t = 1e4 * k_t_over_k_n;
  m.linear.beta = dem::damping_ratio_from_restitution(0.5);
  m.linear.tangential_damping = tangential_damping;
  m.tangential.mu = 0.6;
  return m;
}

// One contact as the pair pass sees it, and its stored history.
struct Contact {
  dem::Vec3 d, v_rel, w_i, w_j;
  double r_i, r_j, m_eff;
  dem::ContactHistory h;
};

// Contacts of 0.4-0.6 mm grains overlapping by up to 1 % of a radius, of every kind the
// tangential model branches on: the spring zero, along the normal (projects to zero), small
// (sticks) or large (slides), a spring that slides at once.
std::vector<Contact> contacts(std::size_t n, std::uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.0, 1.0);
  std::vector<Contact> out;
  for (std::size_t e = 0; e < n; ++e) {
    Contact c;
    c.r_i = 4e-4 + 2e-4 * pos(rng);
    c.r_j = 4e-4 + 2e-4 * pos(rng);
    dem::Vec3 dir{u(rng), u(rng), u(rng)};
    dir = (1.0 / dem::norm(dir)) * dir;
    const double dist = (c.r_i + c.r_j) * (1.0 - 0.01 * pos(rng));
    c.d = dist * dir;
    c.m_eff = 1e-6 * (0.5 + pos(rng));
    c.v_rel = 0.05 * dem::Vec3{u(rng), u(rng), u(rng)};
    c.w_i = 50.0 * dem::Vec3{u(rng), u(rng), u(rng)};
    c.w_j = 50.0 * dem::Vec3{u(rng), u(rng), u(rng)};
    switch (e % 5) {
      case 0:
        break;  // no spring yet
      case 1:
        c.h.xi = 1e-6 * dir;
        break;  // along the normal
      case 2:
        c.h.xi = 1e-8 * dem::Vec3{u(rng), u(rng), u(rng)};
        break;  // sticks
      case 3:
        c.h.xi = 1e-5 * dem::Vec3{u(rng), u(rng), u(rng)};
        break;  // slides
      default:
        c.h.xi = 2e-6 * dem::Vec3{u(rng), u(rng), u(rng)};
        break;  // either
    }
    out.push_back(c);
  }
  return out;
}

std::uint64_t bits(double v) {
  return std::bit_cast<std::uint64_t>(v);
}

// Runs kernel `kern` on the contacts in batches and checks every output against eval.
void expect_kernel_equals_eval(dem::BatchKernel kern, const dem::ContactModel& law,
                               const std::vector<Contact>& cs) {
  const double dt = 2e-6;
  const bool need_r_eff =
      law.hertz || law.rolling.mu_r > 0.0 || law.cohesion.law != dem::CohesionLaw::none;
  std::vector<dem::Vec3> xi(cs.size()), m_roll(cs.size());
  for (std::size_t e = 0; e < cs.size(); ++e) {
    xi[e] = cs[e].h.xi;
    m_roll[e] = cs[e].h.m_roll;
  }
  std::size_t slides = 0;
  for (std::size_t first = 0; first < cs.size(); first += dem::ContactBatch::kCapacity) {
    dem::ContactBatch b;
    b.n = std::min(dem::ContactBatch::kCapacity, cs.size() - first);
    for (std::size_t e = 0; e < b.n; ++e) {
      const Contact& c = cs[first + e];
      b.k[e] = static_cast<std::uint32_t>(first + e);
      b.i[e] = 0;
      b.dx[e] = c.d.x;
      b.dy[e] = c.d.y;
      b.dz[e] = c.d.z;
      b.d2[e] = dem::dot(c.d, c.d);
      b.r_i[e] = c.r_i;
      b.r_j[e] = c.r_j;
      b.m_eff[e] = c.m_eff;
      b.vx[e] = c.v_rel.x;
      b.vy[e] = c.v_rel.y;
      b.vz[e] = c.v_rel.z;
      b.wix[e] = c.w_i.x;
      b.wiy[e] = c.w_i.y;
      b.wiz[e] = c.w_i.z;
      b.wjx[e] = c.w_j.x;
      b.wjy[e] = c.w_j.y;
      b.wjz[e] = c.w_j.z;
      b.xix[e] = c.h.xi.x;
      b.xiy[e] = c.h.xi.y;
      b.xiz[e] = c.h.xi.z;
    }
    const double worst = dem::eval_batch(kern, law, dt, {xi.data(), m_roll.data()}, b);
    double worst_ref = 0.0;
    for (std::size_t e = 0; e < b.n; ++e) {
      // The reference: what the pair pass computed for the contact in place.
      const Contact& c = cs[first + e];
      const double d2 = dem::dot(c.d, c.d);
      const double dist = std::sqrt(d2);
      const dem::Vec3 nrm = (1.0 / dist) * c.d;
      const double r_sum = c.r_i + c.r_j;
      const double overlap = r_sum - dist;
      worst_ref = std::max(worst_ref, overlap / (2.0 * std::min(c.r_i, c.r_j)));
      const double r_eff = need_r_eff ? c.r_i * c.r_j / r_sum : 0.0;
      dem::ContactHistory h = c.h;
      const dem::ContactOut o =
          law.eval(nrm, overlap, c.r_i, c.r_j, c.m_eff, r_eff, c.v_rel, c.w_i, c.w_j, dt, h);
      const dem::Vec3 xi_new = kern == dem::BatchKernel::generic
                                   ? xi[first + e]
                                   : dem::Vec3{b.xix[e], b.xiy[e], b.xiz[e]};
      const double got[] = {b.fx[e],  b.fy[e],  b.fz[e],  b.tix[e], b.tiy[e], b.tiz[e],
                            b.tjx[e], b.tjy[e], b.tjz[e], xi_new.x, xi_new.y, xi_new.z};
      const double want[] = {o.f.x,   o.f.y,   o.f.z,   o.t_i.x, o.t_i.y, o.t_i.z,
                             o.t_j.x, o.t_j.y, o.t_j.z, h.xi.x,  h.xi.y,  h.xi.z};
      for (std::size_t q = 0; q < 12; ++q) {
        ASSERT_EQ(bits(got[q]), bits(want[q]))
            << dem::batch_kernel_name(kern) << ": contact " << first + e << ", output " << q
            << " (f, t_i, t_j, xi): " << got[q] << " vs " << want[q];
      }
      if (kern == dem::BatchKernel::generic) {
        EXPECT_EQ(bits(m_roll[first + e].x), bits(h.m_roll.x));
        EXPECT_EQ(bits(m_roll[first + e].y), bits(h.m_roll.y));
        EXPECT_EQ(bits(m_roll[first + e].z), bits(h.m_roll.z));
      }
      const dem::Vec3 f_t = o.f - (dem::dot(o.f, nrm)) * nrm;
      // The Coulomb limit takes the normal model's force: the cohesion's attraction added back.
      const double f_coh = law.cohesion.force_n(overlap, c.r_i, c.r_j, r_eff);
      if (dem::norm(f_t) >= 0.999999 * law.tangential.mu * std::abs(dem::dot(o.f, nrm) + f_coh)) {
        ++slides;
      }
    }
    EXPECT_EQ(bits(worst), bits(worst_ref)) << dem::batch_kernel_name(kern);
  }
  // The set must exercise both branches of the Coulomb cap for the check to mean anything.
  EXPECT_GT(slides, cs.size() / 10) << "too few sliding contacts";
  EXPECT_LT(slides, cs.size() - cs.size() / 10) << "too few sticking contacts";
}

const dem::BatchKernel kLinearKernels[] = {
    dem::BatchKernel::linear_sse2, dem::BatchKernel::linear_avx2, dem::BatchKernel::linear_avx512};

}  // namespace

TEST(ContactBatch, EveryLinearKernelGivesTheScalarLawsBits) {
  // 1,000 contacts: full batches and a partial one (the kernels' vector remainder too).
  const std::vector<Contact> cs = contacts(1000, 7);
  int ran = 0;
  for (const dem::BatchKernel kern : kLinearKernels) {
    if (!dem::batch_kernel_available(kern)) {
      std::printf("%s: not on this CPU, skipped\n", dem::batch_kernel_name(kern));
      continue;
    }
    ++ran;
    for (const dem::ContactModel& law :
         {linear_law(1.0, true), linear_law(1.0, false), linear_law(0.7, true)}) {
      expect_kernel_equals_eval(kern, law, cs);
    }
  }
  EXPECT_GE(ran, 1);  // the baseline kernel runs everywhere
}

TEST(ContactBatch, TheGenericKernelCoversHertzAndRollingResistance) {
  const std::vector<Contact> cs = contacts(300, 11);
  dem::ContactModel hertz = linear_law(1.0, true);
  hertz.hertz = true;
  hertz.hertz_model.young_eff = 5e6;
  hertz.hertz_model.shear_eff = 2e6;
  hertz.hertz_model.beta = hertz.linear.beta;
  dem::ContactModel rolling = linear_law(1.0, true);
  rolling.rolling.mu_r = 0.1;
  EXPECT_EQ(dem::batch_kernel_for(hertz), dem::BatchKernel::generic);
  EXPECT_EQ(dem::batch_kernel_for(rolling), dem::BatchKernel::generic);
  expect_kernel_equals_eval(dem::BatchKernel::generic, hertz, cs);
  expect_kernel_equals_eval(dem::BatchKernel::generic, rolling, cs);
  // Cohesion: van der Waals on the linear law, SJKR on Hertz.
  dem::ContactModel vdw = linear_law(1.0, true);
  vdw.cohesion.law = dem::CohesionLaw::vdw;
  vdw.cohesion.hamaker_j = 1e-19;
  vdw.cohesion.cutoff_m = 1e-5;
  dem::ContactModel sjkr = hertz;
  sjkr.cohesion.law = dem::CohesionLaw::sjkr;
  sjkr.cohesion.energy_density_j_m3 = 3e4;
  for (const dem::ContactModel& law : {vdw, sjkr}) {
    EXPECT_EQ(dem::batch_kernel_for(law), dem::BatchKernel::generic);
    expect_kernel_equals_eval(dem::BatchKernel::generic, law, cs);
  }
}

TEST(ContactBatch, TheLinearLawGetsTheBestKernelUnderTheCapOfDosekitDemSimd) {
  const dem::ContactModel law = linear_law(1.0, true);
  ::unsetenv("DOSEKIT_DEM_SIMD");
  const dem::BatchKernel best = dem::batch_kernel_for(law);
  EXPECT_NE(best, dem::BatchKernel::generic);
  EXPECT_TRUE(dem::batch_kernel_available(best));
  for (const dem::BatchKernel k : kLinearKernels) {  // nothing better than `best` is available
    if (k > best) {
      EXPECT_FALSE(dem::batch_kernel_available(k)) << dem::batch_kernel_name(k);
    }
  }
  ::setenv("DOSEKIT_DEM_SIMD", "off", 1);
  EXPECT_EQ(dem::batch_kernel_for(law), dem::BatchKernel::generic);
  ::setenv("DOSEKIT_DEM_SIMD", "sse2", 1);
  EXPECT_EQ(dem::batch_kernel_for(law), dem::BatchKernel::linear_sse2);
  ::setenv("DOSEKIT_DEM_SIMD", "avx2", 1);
  EXPECT_EQ(dem::batch_kernel_for(law), dem::batch_kernel_available(dem::BatchKernel::linear_avx2)
                                            ? dem::BatchKernel::linear_avx2
                                            : dem::BatchKernel::linear_sse2);
  ::setenv("DOSEKIT_DEM_SIMD", "avx9000", 1);  // unknown: ignored, the best kernel runs
  EXPECT_EQ(dem::batch_kernel_for(law), best);
  ::unsetenv("DOSEKIT_DEM_SIMD");
}
