// Contact-law kernels over a batch of touching pairs (contact_batch.hpp). The linear kernel is
// written once (linear_body) and compiled three times: for the x86-64 baseline (SSE2, 2 lanes)
// and, in functions with a target attribute, for AVX2 (4) and AVX-512 (8); eval_batch picks
// one at run time from what the CPU has. Built with -ffp-contract=off (no FMA contraction,
// which AVX-512 would otherwise allow) and -fno-math-errno (a sqrt is then one instruction the
// vectoriser can use); both leave every result equal to ContactModel::eval's.
#include "dosekit/dem/engine/contact/contact_batch.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace dosekit::dem {
namespace {

inline Vec3 select(bool c, Vec3 a, Vec3 b) {
  return {c ? a.x : b.x, c ? a.y : b.y, c ? a.z : b.z};
}

// The linear law with the Cundall-Strack tangential spring, no rolling resistance and no
// cohesion: the
// operations of ContactModel::eval (normal_linear.hpp, tangential_history.hpp) in the same
// order, with the branches of the tangential model computed both ways and selected, so that
// the loop has no control flow and vectorises across contacts.
// The tangential dashpot's three cases (NormalLinear::eval), a template parameter: a select on
// a loop-invariant flag inside the loop would keep it from vectorising.
enum class DampT { off, same_as_normal, own };

template <DampT kDampT>
[[gnu::always_inline]] inline double linear_body(const ContactModel& law, double dt,
                                                 ContactBatch& b) {
  const double k_n = law.linear.k_n, k_t = law.linear.k_t;
  const double two_beta = 2.0 * law.linear.beta;  // eval: 2.0 * beta * sqrt(..), left to right
  const double mu = law.tangential.mu;
  const double neg_inv_k_t = -1.0 / k_t;
  const std::size_t n = b.n;
  // Restrict pointers: the compiler may then assume the outputs alias no input.
  const double* __restrict dx = b.dx;
  const double* __restrict dy = b.dy;
  const double* __restrict dz = b.dz;
  const double* __restrict d2 = b.d2;
  const double* __restrict ri = b.r_i;
  const double* __restrict rj = b.r_j;
  const double* __restrict m_eff = b.m_eff;
  const double* __restrict vx = b.vx;
  const double* __restrict vy = b.vy;
  const double* __restrict vz = b.vz;
  const double* __restrict wix = b.wix;
  const double* __restrict wiy = b.wiy;
  const double* __restrict wiz = b.wiz;
  const double* __restrict wjx = b.wjx;
  const double* __restrict wjy = b.wjy;
  const double* __restrict wjz = b.wjz;
  double* __restrict xix = b.xix;
  double* __restrict xiy = b.xiy;
  double* __restrict xiz = b.xiz;
  double* __restrict rel = b.rel;
  double* __restrict fx = b.fx;
  double* __restrict fy = b.fy;
  double* __restrict fz = b.fz;
  double* __restrict tix = b.tix;
  double* __restrict tiy = b.tiy;
  double* __restrict tiz = b.tiz;
  double* __restrict tjx = b.tjx;
  double* __restrict tjy = b.tjy;
  double* __restrict tjz = b.tjz;
  // No `omp simd` here: its lowering runs before inlining and turns every Vec3 temporary into
  // a per-lane array; the plain auto-vectoriser sees the loop after inlining, without them.
  for (std::size_t e = 0; e < n; ++e) {
    const double r_i = ri[e], r_j = rj[e];
    const double dist = std::sqrt(d2[e]);
    const Vec3 nrm = (1.0 / dist) * Vec3{dx[e], dy[e], dz[e]};
    const double overlap = (r_i + r_j) - dist;
    const double r_min = r_j < r_i ? r_j : r_i;  // std::min, by value
    rel[e] = overlap / (2.0 * r_min);
    const Vec3 v_rel{vx[e], vy[e], vz[e]};
    const Vec3 w_i{wix[e], wiy[e], wiz[e]};
    const Vec3 w_j{wjx[e], wjy[e], wjz[e]};
    // Normal: F_n = k_n delta - gamma_n v_n (NormalLinear::eval).
    const double v_n = dot(v_rel, nrm);
    const double gamma_n = two_beta * std::sqrt(m_eff[e] * k_n);
    double gamma_t = 0.0;
    if constexpr (kDampT == DampT::same_as_normal) gamma_t = gamma_n;
    if constexpr (kDampT == DampT::own) gamma_t = two_beta * std::sqrt(m_eff[e] * k_t);
    const double f_n = k_n * overlap - gamma_n * v_n;
    const double f_abs = f_n < 0.0 ? -f_n : f_n;
    const Vec3 v_c = v_rel - cross(r_i * w_i + r_j * w_j, nrm);
    const Vec3 v_t = v_c - dot(v_c, nrm) * nrm;
    // Tangential spring (TangentialHistory::eval): rotate onto the tangent plane keeping the
    // length (only where the spring is not zero), add the slip, cap at the Coulomb cone.
    Vec3 xi{xix[e], xiy[e], xiz[e]};
    const double xi2 = dot(xi, xi);
    const Vec3 p = xi - dot(xi, nrm) * nrm;
    const double p2 = dot(p, p);
    const Vec3 rotated = select(p2 > 0.0, std::sqrt(xi2 / p2) * p, Vec3{});
    xi = select(xi2 > 0.0, rotated, xi);
    xi = xi + dt * v_t;
    Vec3 f_t = -(k_t * xi) - gamma_t * v_t;
    const double f2 = dot(f_t, f_t);
    const double f_max = mu * f_abs;
    const bool slide = f2 > f_max * f_max;
    f_t = select(slide, (f_max / std::sqrt(f2)) * f_t, f_t);
    xi = select(slide, neg_inv_k_t * (f_t + gamma_t * v_t), xi);
    // Assembly (ContactModel::eval).
    const Vec3 nxf = cross(nrm, f_t);
    const Vec3 f = f_n * nrm + f_t;  // eval's (f_n - f_coh) * n + f_t: f_coh = 0, f_n - 0 = f_n
    const Vec3 t_i = (-r_i) * nxf;
    const Vec3 t_j = (-r_j) * nxf;
    fx[e] = f.x;
    fy[e] = f.y;
    fz[e] = f.z;
    tix[e] = t_i.x;
    tiy[e] = t_i.y;
    tiz[e] = t_i.z;
    tjx[e] = t_j.x;
    tjy[e] = t_j.y;
    tjz[e] = t_j.z;
    xix[e] = xi.x;
    xiy[e] = xi.y;
    xiz[e] = xi.z;
  }
  double worst = 0.0;  // max is exact: the order does not matter
  for (std::size_t e = 0; e < n; ++e) worst = std::max(worst, rel[e]);
  return worst;
}

[[gnu::always_inline]] inline double linear_any(const ContactModel& law, double dt,
                                                ContactBatch& b) {
  if (!law.linear.tangential_damping) return linear_body<DampT::off>(law, dt, b);
  if (law.linear.k_t == law.linear.k_n) return linear_body<DampT::same_as_normal>(law, dt, b);
  return linear_body<DampT::own>(law, dt, b);
}

double linear_sse2(const ContactModel& law, double dt, ContactBatch& b) {
  return linear_any(law, dt, b);
}

#if defined(__x86_64__) && defined(__GNUC__)
#define DOSEKIT_HAVE_X86_KERNELS 1
[[gnu::target("avx2")]] double linear_avx2(const ContactModel& law, double dt, ContactBatch& b) {
  return linear_any(law, dt, b);
}
[[gnu::target("avx512f")]] double linear_avx512(const ContactModel& law, double dt,
                                                ContactBatch& b) {
  return linear_any(law, dt, b);
}
#endif

// Any law: ContactModel::eval per contact, the history updated in place.
double generic(const ContactModel& law, double dt, PairHistory hist, ContactBatch& b) {
  const bool need_r_eff =
      law.hertz || law.rolling.mu_r > 0.0 || law.cohesion.law != CohesionLaw::none;
  double worst = 0.0;
  for (std::size_t e = 0; e < b.n; ++e) {
    const double r_i = b.r_i[e], r_j = b.r_j[e];
    const double r_sum = r_i + r_j;
    const double dist = std::sqrt(b.d2[e]);
    const Vec3 nrm = (1.0 / dist) * Vec3{b.dx[e], b.dy[e], b.dz[e]};
    const double overlap = r_sum - dist;
    worst = std::max(worst, overlap / (2.0 * std::min(r_i, r_j)));
    const double r_eff = need_r_eff ? r_i * r_j / r_sum : 0.0;  // else unused
    const Vec3 v_rel{b.vx[e], b.vy[e], b.vz[e]};
    const Vec3 w_i{b.wix[e], b.wiy[e], b.wiz[e]};
    const Vec3 w_j{b.wjx[e], b.wjy[e], b.wjz[e]};
    const std::uint32_t k = b.k[e];
    ContactHistory h{hist.xi[k], hist.m_roll[k]};
    const ContactOut o =
        law.eval(nrm, overlap, r_i, r_j, b.m_eff[e], r_eff, v_rel, w_i, w_j, dt, h);
    hist.xi[k] = h.xi;
    hist.m_roll[k] = h.m_roll;
    b.fx[e] = o.f.x;
    b.fy[e] = o.f.y;
    b.fz[e] = o.f.z;
    b.tix[e] = o.t_i.x;
    b.tiy[e] = o.t_i.y;
    b.tiz[e] = o.t_i.z;
    b.tjx[e] = o.t_j.x;
    b.tjy[e] = o.t_j.y;
    b.tjz[e] = o.t_j.z;
  }
  return worst;
}

// DOSEKIT_DEM_SIMD caps the kernel: off (generic), sse2, avx2, avx512 (the default: the best
// the CPU has). An unknown value is ignored (the default), as a typo must not stop a run.
BatchKernel simd_cap() {
  const char* v = std::getenv("DOSEKIT_DEM_SIMD");
  if (v == nullptr) return BatchKernel::linear_avx512;
  if (std::strcmp(v, "off") == 0) return BatchKernel::generic;
  if (std::strcmp(v, "sse2") == 0) return BatchKernel::linear_sse2;
  if (std::strcmp(v, "avx2") == 0) return BatchKernel::linear_avx2;
  return BatchKernel::linear_avx512;
}

}  // namespace

bool batch_kernel_available(BatchKernel k) {
  switch (k) {
    case BatchKernel::generic:
    case BatchKernel::linear_sse2:
      return true;
#ifdef DOSEKIT_HAVE_X86_KERNELS
    case BatchKernel::linear_avx2:
      return __builtin_cpu_supports("avx2");
    case BatchKernel::linear_avx512:
      return __builtin_cpu_supports("avx512f");
#else
    default:
      return false;
#endif
  }
  return false;
}

BatchKernel batch_kernel_for(const ContactModel& law) {
  const BatchKernel cap = simd_cap();
  if (law.hertz || law.rolling.mu_r > 0.0 || law.cohesion.law != CohesionLaw::none ||
      cap == BatchKernel::generic) {
    return BatchKernel::generic;
  }
  for (BatchKernel k : {BatchKernel::linear_avx512, BatchKernel::linear_avx2}) {
    if (k <= cap && batch_kernel_available(k)) return k;
  }
  return BatchKernel::linear_sse2;
}

const char* batch_kernel_name(BatchKernel k) {
  switch (k) {
    case BatchKernel::generic:
      return "generic";
    case BatchKernel::linear_sse2:
      return "linear-sse2";
    case BatchKernel::linear_avx2:
      return "linear-avx2";
    case BatchKernel::linear_avx512:
      return "linear-avx512";
  }
  return "?";
}

double eval_batch(BatchKernel kern, const ContactModel& law, double dt, PairHistory hist,
                  ContactBatch& b) {
  switch (kern) {
    case BatchKernel::generic:
      return generic(law, dt, hist, b);
    case BatchKernel::linear_sse2:
      return linear_sse2(law, dt, b);
#ifdef DOSEKIT_HAVE_X86_KERNELS
    case BatchKernel::linear_avx2:
      return linear_avx2(law, dt, b);
    case BatchKernel::linear_avx512:
      return linear_avx512(law, dt, b);
#else
    default:
      return linear_sse2(law, dt, b);
#endif
  }
  return generic(law, dt, hist, b);
}

}  // namespace dosekit::dem
