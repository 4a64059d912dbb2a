// Verlet neighbour list with a skin, built by cell binning after a spatial (cell-order) sort.
// Half list: each pair once, i < j, stored CSR by i; a reverse CSR lists for each grain the
// pairs where it is j, so that forces are gathered per grain in a fixed order (results do
// not depend on the thread count). Contact history is carried across rebuilds (each new pair
// is looked up in the old list by the grains' old indices).
#pragma once

#include <cstdint>
#include <vector>

#include "dosekit/dem/engine/contact/contact_model.hpp"
#include "dosekit/dem/engine/particles.hpp"
#include "dosekit/dem/engine/walls.hpp"

namespace dosekit::dem {

/// One periodic axis: coordinates wrap into [lo, hi), pairs use the minimum image.
struct PeriodicAxis {
  bool on = false;
  double lo = 0.0, hi = 0.0;
  [[nodiscard]] double length() const { return hi - lo; }
};

/// Minimum image of a separation d along a periodic axis of length L. Coordinates are wrapped
/// into the cell at every list build and grains move less than half the skin between builds,
/// so |d| < 1.5 L and one fold suffices: d - L nearbyint(d / L) without the library call (the
/// two differ only within an ulp of |d| = L/2, far outside any contact or list cut-off, which
/// the build requires to be under a third of L).
[[nodiscard]] inline double min_image(double d, double L) {
  return d > 0.5 * L ? d - L : d < -0.5 * L ? d + L : d;
}

/// Periodic boundaries along x and/or y (z never: gravity and the outlet are along it).
/// The slot hopper is periodic along y (its slit); the chute benchmark along x and y.
struct Periodic {
  PeriodicAxis x, y;
  [[nodiscard]] bool any() const { return x.on || y.on; }
};

/// Axis-aligned box that bounds the cell grid (grains outside are clamped to its edge cells).
struct Bounds {
  Vec3 lo, hi;
};

struct NeighborList {
  std::vector<std::uint32_t> start;    ///< size N+1: pairs of i are [start[i], start[i+1])
  std::vector<std::uint32_t> partner;  ///< j of each pair
  /// i of each pair (derived from start by prepare_scratch): the pair pass walks a block's
  /// pairs as one flat run, not grain by grain.
  std::vector<std::uint32_t> owner;
  // Contact history per pair (ContactHistory's two parts, apart: the pair pass of the linear
  // law streams the springs only, and half the bytes of a pair's history go unread).
  std::vector<Vec3> xi;      ///< per pair: tangential spring (m)
  std::vector<Vec3> m_roll;  ///< per pair: rolling torque on grain i (N m)
  [[nodiscard]] ContactHistory history(std::size_t k) const { return {xi[k], m_roll[k]}; }
  void set_history(std::size_t k, const ContactHistory& h) {
    xi[k] = h.xi;
    m_roll[k] = h.m_roll;
  }
  std::vector<std::uint32_t> rstart;  ///< size N+1: reverse CSR
  std::vector<std::uint32_t> rpair;   ///< pair indices where the grain is j, ascending
  std::vector<std::uint32_t> wstart;  ///< size N+1: walls near each grain
  std::vector<std::uint16_t> wlist;
  std::vector<double> x0, y0, z0;  ///< positions at the last build
  // Scratch for the pair pass: force on i and torque on j of a contact whose j the pass cannot
  // sum straight (see rmin), stored at the pair's position in the reverse list (rpos), so that
  // the per-grain gather reads them in sequence. Written and read in the same step, for the
  // same contacts: sized at a build, never cleared.
  std::vector<Vec3> pair_f, pair_tj;
  std::vector<std::uint32_t> rpos;  ///< per pair: its index in rpair (rpair[rpos[k]] == k)
  /// Per grain: the smallest i of the pairs where it is j (the grain itself when there are
  /// none). A thread whose block of grains holds j and rmin[j] holds all of j's reactions and
  /// sums them straight into j's accumulator; otherwise they go through the slots above.
  std::vector<std::uint32_t> rmin;
  /// Size N+1: rmin_tail[b] = the smallest rmin[j] over j >= b (rmin_tail[N] = N). The pairs
  /// of the grains before rmin_tail[b] have every j below b: a thread whose block ends at b
  /// reads no grain of a later block until its pair pass reaches start[rmin_tail[b]]
  /// (System::compute_forces).
  std::vector<std::uint32_t> rmin_tail;
  std::vector<std::uint8_t> touching;  ///< per pair: in contact at the last force pass
  /// Per pair: effective mass m_i m_j / (m_i + m_j); a frozen grain (inv_m = 0) counts as
  /// infinitely heavy, so m* is the other grain's mass.
  std::vector<double> m_eff;

  /// Drops inactive grains, sorts the rest into cell order, wraps periodic coordinates and
  /// rebuilds the lists; history of surviving contacts is kept. Pairs of two frozen grains
  /// are not listed (they never interact). `threads` >= 1.
  void build(Particles& p, const std::vector<Wall>& walls, double skin, const Periodic& per,
             const Bounds& bounds, int threads);
  /// Derives rpos from rpair, owner, rmin, the pairs' effective masses, and sizes the pair scratch
  /// (after build or a checkpoint load; on `threads` >= 1); counts a new generation of the lists.
  void prepare_scratch(const Particles& p, int threads);
  /// Counts the lists built or loaded (prepare_scratch): what depends on them can tell when
  /// they changed.
  std::uint64_t generation = 0;
  [[nodiscard]] std::size_t pairs() const { return partner.size(); }

  // build's buffers, kept between builds for their capacity (not state: never saved).
  std::vector<std::uint32_t> prev_start_, prev_partner_, new_index_;
  std::vector<Vec3> prev_xi_, prev_m_roll_;
  std::vector<std::vector<std::uint32_t>> found_;
  std::vector<std::vector<std::uint16_t>> wfound_;

 private:
  // build's steps that work on the lists' own buffers (the others are file-local in
  // neighbor_list.cpp).
  /// Swaps the lists into the prev_ buffers, whose capacity the new lists then reuse.
  void take_old_lists();
  /// The history of the old lists' contacts (prev_, by the grains' old indices) onto the new
  /// pairs; `order[k]` is the old index of new grain k, `n_old` the old grain count.
  void carry_history(const std::vector<std::uint32_t>& order, std::size_t n_old, int threads);
  /// Gives the prev_ buffers room for lists of the present size.
  void spare_old_lists();
};

}  // namespace dosekit::dem
