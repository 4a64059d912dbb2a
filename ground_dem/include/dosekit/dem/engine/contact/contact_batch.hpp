// The contact law over a batch of touching grain pairs, in structure-of-arrays order, so that
// the linear law (the default, and the LAMMPS chute's Hooke law) runs in SIMD lanes across
// contacts: a grain has only 3-5 listed pairs, too few to vectorise over, but a batch of
// contacts from many grains is. The pair pass (system.cpp) collects the touching pairs of a
// run of grains here, evaluates them with eval_batch and scatters the results.
//
// Every kernel gives results bit-identical to ContactModel::eval on each contact: the same
// operations in the same order (no FMA contraction, the file is built with -ffp-contract=off),
// branches replaced by selects. tests/ground_dem/test_contact_batch.cpp holds them to that.
#pragma once

#include <cstddef>
#include <cstdint>

#include "dosekit/dem/engine/contact/contact_model.hpp"

namespace dosekit::dem {

/// Touching pairs of one batch, with their inputs gathered by the collector (so that a kernel
/// reads contiguous arrays only: the compiler vectorises that on every x86-64 level, whereas
/// indexed loads it does not). eval_batch fills the outputs.
struct ContactBatch {
  static constexpr std::size_t kCapacity = 128;
  // Inputs: the pair and its grain i; the separation d = x_i - x_j (minimum image) and |d|^2;
  // the radii, the pair's m*, v_rel = v_i - v_j, the spins; the pair's tangential spring.
  alignas(64) std::uint32_t k[kCapacity];
  alignas(64) std::uint32_t i[kCapacity];
  alignas(64) double dx[kCapacity], dy[kCapacity], dz[kCapacity], d2[kCapacity];
  alignas(64) double r_i[kCapacity], r_j[kCapacity], m_eff[kCapacity];
  alignas(64) double vx[kCapacity], vy[kCapacity], vz[kCapacity];
  alignas(64) double wix[kCapacity], wiy[kCapacity], wiz[kCapacity];
  alignas(64) double wjx[kCapacity], wjy[kCapacity], wjz[kCapacity];
  /// In: the stored spring; out (SIMD kernels, which do not write the history): the spring
  /// to store back. The generic kernel updates the history in place instead.
  alignas(64) double xix[kCapacity], xiy[kCapacity], xiz[kCapacity];
  // Outputs: force on i (j gets minus it), torques on i and j.
  alignas(64) double fx[kCapacity], fy[kCapacity], fz[kCapacity];
  alignas(64) double tix[kCapacity], tiy[kCapacity], tiz[kCapacity];
  alignas(64) double tjx[kCapacity], tjy[kCapacity], tjz[kCapacity];
  alignas(64) double rel[kCapacity];  ///< scratch: overlap / smaller diameter
  std::size_t n = 0;
};

/// Which kernel eval_batch runs for a law on this CPU.
enum class BatchKernel {
  generic,       ///< ContactModel::eval per contact (Hertz, rolling resistance, cohesion)
  linear_sse2,   ///< linear law, no rolling, no cohesion: 2 lanes (x86-64 baseline; elsewhere the
                 ///< compiler's baseline for the CPU)
  linear_avx2,   ///< 4 lanes
  linear_avx512  ///< 8 lanes
};

/// The fastest kernel for `law` that this CPU runs; `generic` where no SIMD kernel covers the
/// law (Hertz, rolling resistance, cohesion). DOSEKIT_DEM_SIMD in the environment caps it: `off`
/// (the scalar law per contact), `sse2`, `avx2`, `avx512`; results are the same bits under each.
[[nodiscard]] BatchKernel batch_kernel_for(const ContactModel& law);
[[nodiscard]] const char* batch_kernel_name(BatchKernel k);
/// Whether this CPU can run kernel `k` (generic and sse2 always; on x86-64 only).
[[nodiscard]] bool batch_kernel_available(BatchKernel k);

/// The per-pair history arrays (NeighborList::xi, NeighborList::m_roll), indexed by pair.
struct PairHistory {
  Vec3* xi = nullptr;
  Vec3* m_roll = nullptr;
};

/// Evaluates the law on the batch's b.n contacts with kernel `kern` (which must cover the law
/// and be available): fills the outputs, updates the history (`hist`, per pair: in place for
/// `generic`; into b.xi* for the SIMD kernels, which the caller stores back, and which never
/// read or write m_roll: their law has no rolling resistance), and returns the largest
/// overlap / smaller diameter of the batch (0 for an empty one).
double eval_batch(BatchKernel kern, const ContactModel& law, double dt, PairHistory hist,
                  ContactBatch& b);

}  // namespace dosekit::dem
