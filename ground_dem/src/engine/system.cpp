#include "dosekit/dem/engine/system.hpp"

#include "dosekit/dem/engine/contact/contact_batch.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <omp.h>

namespace dosekit::dem {
namespace {

// Velocities a half kick h ahead, where the velocity-dependent forces (dashpots) are evaluated.
inline void predict_velocity(Particles& q, std::size_t i, double h) {
  q.pv[i] = {q.vx[i] + h * q.fx[i] * q.inv_m[i], q.vy[i] + h * q.fy[i] * q.inv_m[i],
             q.vz[i] + h * q.fz[i] * q.inv_m[i], q.wx[i] + h * q.tx[i] * q.inv_i[i],
             q.wy[i] + h * q.ty[i] * q.inv_i[i], q.wz[i] + h * q.tz[i] * q.inv_i[i]};
}

// The smallest i (0 <= i <= n) with C(i) >= target, where C(i) is the work of the grains
// before i (weight(k) each, at least 1) and C(edge) = at; also C there. A walk from the last
// pass's edge, which moves a few grains a step: a prefix sum of the work over every grain
// would run serially between the passes.
template <class Weight>
std::size_t walk_edge(std::size_t edge, std::uint64_t at, std::uint64_t target, std::size_t n,
                      const Weight& weight, std::uint64_t& at_found) {
  std::size_t i = edge;
  std::uint64_t c = at;
  while (c < target && i < n) c += weight(i++);
  while (i > 0 && c - weight(i - 1) >= target) c -= weight(--i);
  at_found = c;
  return i;
}

// Relative costs of the pair pass's parts, in units of one listed pair that is not in
// contact (from the instruction counts of the passes, callgrind on the hopper): a pair that
// touches (collected, evaluated, scattered) about 4, i.e. 3 on top of its listing; a grain's
// own work 2.
constexpr std::uint64_t kPairWork = 1, kContactWork = 3, kGrainWork = 2;

// How far ahead in the list the pair pass prefetches the pairs' springs (in pairs, one
// prefetch every second pair: a 64-byte line holds 2.7 springs of 24 bytes). Only the contacts'
// springs are read, in ascending order but with gaps the hardware prefetcher does not follow.
// m* is read in the same pattern but not prefetched: that gains nothing.
constexpr std::uint32_t kSpringAhead = 128;

// Moves the threads' shares (fractions summing to 1) towards their measured speeds in the
// last pass, amount[t] / busy[t] (work units, or grains, per second of busy time), smoothed by
// 1/4 a step (a moment's stall moves them little); none falls below a quarter of an equal
// part. A thread that had nothing to do or no measurable time teaches nothing: the shares
// stay. `rate` is scratch.
void follow_speeds(std::vector<double>& share, const std::vector<double>& amount,
                   const std::vector<double>& busy, std::vector<double>& rate) {
  const std::size_t team = share.size();
  rate.assign(team, 0.0);
  double total = 0.0;
  for (std::size_t t = 0; t < team; ++t) {
    if (amount[t] == 0.0 || !(busy[t] > 0.0)) return;
    rate[t] = amount[t] / busy[t];
    total += rate[t];
  }
  const double floor = 0.25 / static_cast<double>(team);
  double sum = 0.0;
  for (std::size_t t = 0; t < team; ++t) {
    share[t] = std::max(floor, 0.75 * share[t] + 0.25 * rate[t] / total);
    sum += share[t];
  }
  for (double& x : share) x /= sum;
}

// The first half kick and the drift of velocity Verlet for the grains [lo, hi) (the active
// ones), then the velocities a half kick h ahead (predict_velocity), on the raw arrays; with
// kDisplacement, returns the largest squared displacement since the build among them (the
// rebuild test), else 0.
template <bool kDisplacement>
double integrate_block(Particles& q, const NeighborList& list, std::size_t lo, std::size_t hi,
                       double dt, double h) {
  // Restrict pointers, as in the force pass.
  double* __restrict x = q.x.data();
  double* __restrict y = q.y.data();
  double* __restrict z = q.z.data();
  double* __restrict vx = q.vx.data();
  double* __restrict vy = q.vy.data();
  double* __restrict vz = q.vz.data();
  double* __restrict wx = q.wx.data();
  double* __restrict wy = q.wy.data();
  double* __restrict wz = q.wz.data();
  Particles::Predicted* __restrict pv = q.pv.data();
  const double* __restrict fx = q.fx.data();
  const double* __restrict fy = q.fy.data();
  const double* __restrict fz = q.fz.data();
  const double* __restrict tx = q.tx.data();
  const double* __restrict ty = q.ty.data();
  const double* __restrict tz = q.tz.data();
  const double* __restrict inv_m = q.inv_m.data();
  const double* __restrict inv_i = q.inv_i.data();
  const double* __restrict x0 = list.x0.data();
  const double* __restrict y0 = list.y0.data();
  const double* __restrict z0 = list.z0.data();
  const std::uint8_t* __restrict active = q.active.data();
  double disp2 = 0.0;
  for (std::size_t i = lo; i < hi; ++i) {
    if (active[i]) {
      vx[i] += h * fx[i] * inv_m[i];
      vy[i] += h * fy[i] * inv_m[i];
      vz[i] += h * fz[i] * inv_m[i];
      x[i] += dt * vx[i];
      y[i] += dt * vy[i];
      z[i] += dt * vz[i];
      wx[i] += h * tx[i] * inv_i[i];
      wy[i] += h * ty[i] * inv_i[i];
      wz[i] += h * tz[i] * inv_i[i];
    }
    if constexpr (kDisplacement) {
      const double dx = x[i] - x0[i], dy = y[i] - y0[i], dz = z[i] - z0[i];
      disp2 = std::max(disp2, dx * dx + dy * dy + dz * dz);
    }
    pv[i] = {vx[i] + h * fx[i] * inv_m[i], vy[i] + h * fy[i] * inv_m[i],
             vz[i] + h * fz[i] * inv_m[i], wx[i] + h * tx[i] * inv_i[i],
             wy[i] + h * ty[i] * inv_i[i], wz[i] + h * tz[i] * inv_i[i]};
  }
  return disp2;
}

}  // namespace

/// A thread's block of grains [lo, hi) in a pass over the grains.
struct System::Block {
  std::size_t lo, hi;
  /// Whether the pair pass's thread with this block evaluates every pair where grain j is
  /// the j (pairs are listed by i < j, the smallest such i is rmin[j]): then it sums j's
  /// reactions straight into j's accumulator, else they go through the pairs' slots. The
  /// pair pass asks it of each contact's j; the gather of each grain, with the grain's block
  /// in the pair pass: the same test, so that both agree on every grain.
  [[nodiscard]] bool holds_all(const std::uint32_t* rmin, std::size_t j) const {
    return j < hi && rmin[j] >= lo;
  }
};

// Every pass over the grains gives each thread a contiguous block: the force pass's (the
// integration and the gather work on it), so that a grain's arrays stay in one core's caches
// through the step. Handing out chunks to whichever thread is free instead moves a grain's
// lines between the cores each step. No result depends on the split.
// The calling thread's block (pass_edges_: the first grain of each thread's block, team + 1
// entries), or an equal part of the grains when the edges are not for this team.
System::Block System::own_block() const {
  const std::size_t n = p.size();
  const auto team = static_cast<std::size_t>(omp_get_num_threads());
  const auto me = static_cast<std::size_t>(omp_get_thread_num());
  if (pass_edges_.size() == team + 1 && pass_edges_[team] == n) {
    return {pass_edges_[me], pass_edges_[me + 1]};
  }
  return {n * me / team, n * (me + 1) / team};
}

void System::setup() {
  rebuild();
  predict_velocities(0.0);
  compute_forces(0.0, false);
}

void System::predict_velocities(double h) {
  Particles& q = p;
  const std::size_t n = q.size();
  q.pv.resize(n);
  const long long nn = static_cast<long long>(n);
#pragma omp parallel for num_threads(prm.threads) schedule(static)
  for (long long ii = 0; ii < nn; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    predict_velocity(q, i, h);
  }
}

void System::rebuild() {
  ahead_.valid = false;  // the displacements count from this build
  // A cohesion law with a range (van der Waals) acts up to r_i + r_j + range: the lists reach
  // that far plus the skin, so that a pair unlisted at this build stays out of range while no
  // grain has moved half the skin (the rebuild test in step() is unchanged).
  const double range = std::max(prm.pair.cohesion.range_m(), prm.wall.cohesion.range_m());
  nl.build(p, walls, prm.skin_m + range, prm.periodic, prm.bounds, prm.threads);
  ++rebuilds;
}

std::uint64_t System::weight(std::size_t i) const {
  const bool listed = nl.start.size() == p.size() + 1 && nl.touching.size() == nl.partner.size();
  if (!listed) return kGrainWork;  // no list yet: grains alone
  const std::uint32_t k0 = nl.start[i], k1 = nl.start[i + 1];
  std::uint64_t contacts =
      0;  // (touching: the pair pass's contacts, or the history's after a build)
  for (std::uint32_t k = k0; k < k1; ++k) contacts += nl.touching[k];
  return kGrainWork + kPairWork * (k1 - k0) + kContactWork * contacts;
}

void System::weigh_blocks() {
  const std::size_t team = static_cast<std::size_t>(prm.threads), n = p.size();
  pass_edges_.resize(team + 1);
  block_work_.assign(team, 0);
  for (std::size_t t = 0; t <= team; ++t) pass_edges_[t] = n * t / team;
  const bool listed = nl.start.size() == n + 1 && nl.touching.size() == nl.partner.size();
  for (std::size_t t = 0; t < team; ++t) {  // the sum of weight(i) over the block, by parts
    const std::size_t lo = pass_edges_[t], hi = pass_edges_[t + 1];
    std::uint64_t pairs = 0, contacts = 0;
    if (listed) {  // (by parts, not weight() grain by grain: this runs serially)
      pairs = nl.start[hi] - nl.start[lo];
      const std::uint8_t* flag = nl.touching.data();
      for (std::uint32_t k = nl.start[lo]; k < nl.start[hi]; ++k) contacts += flag[k];
    }
    block_work_[t] = kGrainWork * (hi - lo) + kPairWork * pairs + kContactWork * contacts;
  }
}

void System::place_edges() {
  const std::size_t team = static_cast<std::size_t>(prm.threads), n = p.size();
  std::uint64_t total = 0;
  for (const std::uint64_t w : block_work_) total += w;
  auto weight_of = [this](std::size_t i) { return weight(i); };
  // New edges from the old ones (pass_edges_, C there the block sums before each), the work
  // of each new block (C between its edges) for learn_speeds.
  std::uint64_t at = 0, before = 0;
  edge_scratch_.assign(team + 1, n);
  edge_scratch_[0] = 0;
  pass_work_.assign(team, 0.0);
  for (std::size_t t = 1; t < team; ++t) {
    at += block_work_[t - 1];
    const double from = share_cum_[t];
    const auto target =
        static_cast<std::uint64_t>(static_cast<double>(total) * std::max(from, 0.0));
    std::uint64_t found = total;
    if (from < 1.0) edge_scratch_[t] = walk_edge(pass_edges_[t], at, target, n, weight_of, found);
    pass_work_[t - 1] = static_cast<double>(found - before);
    before = found;
  }
  pass_work_[team - 1] = static_cast<double>(total - before);
  pass_edges_.swap(edge_scratch_);
}

void System::share_work() {
  const auto team = static_cast<std::size_t>(prm.threads);
  if (work_share_.size() != team) work_share_.assign(team, 1.0 / static_cast<double>(team));
  share_cum_.resize(team + 1);
  share_cum_[0] = 0.0;
  for (std::size_t t = 0; t < team; ++t) share_cum_[t + 1] = share_cum_[t] + work_share_[t];
  share_cum_[team] = 1.0;
}

void System::learn_speeds() {
  const std::size_t team = work_share_.size();
  if (pass_busy_.size() != team || pass_work_.size() != team) return;
  follow_speeds(work_share_, pass_work_, pass_busy_, speed_scratch_);
}

void System::step() {
  const double dt = prm.dt_s;
  const double h = 0.5 * dt;
  const double half_skin = 0.5 * prm.skin_m;
  p.pv.resize(p.size());
  // On more than one thread the last force pass worked out this step's displacements: where
  // the lists hold, the integration runs in this step's force pass (one parallel region a
  // step, a thread's integration and pairs balanced as one). The displacement is exact: the
  // lists change on the same steps as when it is measured after the drift. (One thread has
  // nothing to balance: there working it out costs time that fused steps do not give back.)
  if (prm.fused_steps && ahead_.valid && ahead_.generation == nl.generation && ahead_.dt_s == dt &&
      ahead_.disp2 <= half_skin * half_skin) {
    t_s += dt;
    compute_forces(h, true);
    ++steps;
    ++steps_fused;
    return;
  }
  // Else a pass of its own: first half kick, drift, displacement since the last build (over
  // every grain, active or not) and the velocities predicted to the force time; each thread
  // on its block of the last force pass.
  double disp2 = 0.0;
#pragma omp parallel num_threads(prm.threads) reduction(max : disp2)
  {
    const Block own = own_block();
    disp2 = integrate_block<true>(p, nl, own.lo, own.hi, dt, h);
  }
  if (disp2 > half_skin * half_skin) {
    rebuild();
    predict_velocities(h);  // the rebuild re-sorted the grains (the scratch is not carried)
  }
  t_s += dt;
  compute_forces(h, false);  // the second half kick is done per grain in the force pass
  ++steps;
}

// ---------------------------------------------------------------------------------------------
// The force pass: compute_forces plans it (serially), then each thread runs, on its block,
// the drift (integrate), the pair pass and the gather, and compute_forces closes it.
//
// The hot loops read the arrays through restrict pointers, taken at the top of each step
// (once per thread and pass, or per batch): through the std::vector members the compiler must
// reload every array's address after each store (it cannot prove a store leaves the vectors
// themselves alone). The per-grain parts of the gather are file-local functions that get the
// arrays from the gather's loop, so that they are inlined into it.

/// What every thread of one force pass reads, set before the parallel region.
struct System::ForcePass {
  double dt;       ///< the step (s)
  double kick_h;   ///< the half kick applied at the end of the pass (s); 0: none
  bool integrate;  ///< whether the pass first runs the step's half kick and drift
  Vec3 g;          ///< gravity at the pass's time (m/s^2)
  bool wrap_x, wrap_y;
  double Lx, Ly;             ///< periodic lengths (m), where wrap_x, wrap_y
  const ContactModel* law;   ///< grain-grain
  const ContactModel* wlaw;  ///< grain-wall
  double range;              ///< grain-grain: the pair interacts within r_i + r_j + range (m)
  BatchKernel kern;
  bool spring_out;      ///< the kernel returns the spring in the batch (the SIMD kernels)
  bool split;           ///< more than one thread: the blocks are weighed
  bool look_ahead;      ///< works out the next step's displacements (ahead_)
  bool watch;           ///< lists the grains that leave (prm.watch_exits)
  bool side_x, side_y;  ///< the sides of `box` along x, y are open (not periodic)
  Bounds box;
  double exit_z;  ///< the outlet's height (m)
  std::size_t team;
  std::uint64_t epoch;  ///< this pass's number, for the threads' flags

  /// Whether a grain at x leaves the domain (System::exits).
  [[nodiscard]] bool leaves(const Vec3& x) const {
    return watch &&
           (x.z < exit_z || x.z > box.hi.z || (side_x && (x.x < box.lo.x || x.x > box.hi.x)) ||
            (side_y && (x.y < box.lo.y || x.y > box.hi.y)));
  }
};

namespace {

// |x - x0|^2: the squared displacement of a grain at x since the build put it at x0.
inline double disp2_since(const Vec3& x, double x0, double y0, double z0) {
  const double dx = x.x - x0, dy = x.y - y0, dz = x.z - z0;
  return dx * dx + dy * dy + dz * dz;
}

// The reactions on grain i from the pairs where it is j, read from their slots in the reverse
// list's order (ascending pair index): the order in which the pair pass sums them where it holds
// all of them, so the two give the same bits.
inline void sum_slots(std::size_t i, const std::uint32_t* __restrict rstart,
                      const std::uint32_t* __restrict rpair,
                      const std::uint8_t* __restrict touching, const Vec3* __restrict pair_f,
                      const Vec3* __restrict pair_tj, Vec3& r, Vec3& rt) {
  r = rt = Vec3{};
  for (std::uint32_t k = rstart[i]; k < rstart[i + 1]; ++k) {
    if (!touching[rpair[k]]) continue;
    r = r - pair_f[k];
    rt = rt + pair_tj[k];
  }
}

// Grain i's contacts with the walls listed near it (wlist[k0, k1)), at x_i with radius r_i,
// mass m_i and predicted velocities u_i: adds their forces and torques to f and t, and each
// overlap / diameter to worst. A wall's history lives in one of the grain's kWallSlots slots:
// a wall it no longer touches frees its slot; a wall that finds every slot taken is ignored.
inline void add_wall_contacts(const Wall* walls, const std::uint16_t* wlist, std::uint32_t k0,
                              std::uint32_t k1, WallSlot* slots, const Vec3& x_i, double r_i,
                              double m_i, const Particles::Predicted& u_i, const ContactModel& law,
                              double dt, Vec3& f, Vec3& t, double& worst) {
  for (std::uint32_t k = k0; k < k1; ++k) {
    const int w = wlist[k];
    Vec3 c;
    bool wall_touch = walls[static_cast<std::size_t>(w)].closest_point(x_i, c);
    Vec3 d = x_i - c;
    const double d2 = dot(d, d);
    const double reach = r_i + law.cohesion.range_m();  // contact, or a cohesion law's range
    wall_touch = wall_touch && d2 < reach * reach && d2 > 0.0;
    WallSlot* slot = nullptr;
    for (std::size_t s = 0; s < kWallSlots; ++s) {
      if (slots[s].wall == w) slot = &slots[s];
    }
    if (!wall_touch) {
      if (slot != nullptr) *slot = WallSlot{};
      continue;
    }
    if (slot == nullptr) {
      for (std::size_t s = 0; s < kWallSlots && slot == nullptr; ++s) {
        if (slots[s].wall < 0) slot = &slots[s];
      }
      if (slot == nullptr) continue;
      slot->wall = w;
    }
    const double dist = std::sqrt(d2);
    const Vec3 nrm = (1.0 / dist) * d;
    const double overlap = r_i - dist;
    worst = std::max(worst, overlap / (2.0 * r_i));
    ContactHistory h{{slot->xi[0], slot->xi[1], slot->xi[2]},
                     {slot->m_roll[0], slot->m_roll[1], slot->m_roll[2]}};
    const Vec3 v_i{u_i.vx, u_i.vy, u_i.vz};
    const Vec3 w_i{u_i.wx, u_i.wy, u_i.wz};
    const ContactOut o = law.eval(nrm, overlap, r_i, 0.0, m_i, r_i, v_i, w_i, Vec3{}, dt, h);
    slot->xi[0] = h.xi.x;
    slot->xi[1] = h.xi.y;
    slot->xi[2] = h.xi.z;
    slot->m_roll[0] = h.m_roll.x;
    slot->m_roll[1] = h.m_roll.y;
    slot->m_roll[2] = h.m_roll.z;
    f = f + o.f;
    t = t + o.t_i;
  }
}

// Where the next step's first half kick (of h) and drift (of dt) will put a grain at x with
// velocity v, force f and 1/m im: integrate_block's arithmetic, so the same bits.
inline Vec3 drifted(const Vec3& x, const Vec3& v, const Vec3& f, double im, double h, double dt) {
  return Vec3{x.x + dt * (v.x + h * f.x * im), x.y + dt * (v.y + h * f.y * im),
              x.z + dt * (v.z + h * f.z * im)};
}

}  // namespace

void System::compute_forces(double kick_h, bool integrate) {
  const ForcePass pass = plan_force_pass(kick_h, integrate);
  double worst = worst_overlap_rel;
  double ahead = 0.0;
  std::size_t team_used = pass.team;
#pragma omp parallel num_threads(prm.threads) reduction(max : worst, ahead)
  {
    const double busy_from = omp_get_wtime();
    // This pass's block (place_edges), or an equal part where the team is not the one it was
    // planned for (a nested region, a thread limit): then the next pass is told after it.
    const Block block = own_block();
    const auto me = static_cast<std::size_t>(omp_get_thread_num());
    if (omp_get_thread_num() == 0) team_used = static_cast<std::size_t>(omp_get_num_threads());
    if (integrate) {  // the step's drift of this block, then the pass reads its positions
      integrate_block<false>(p, nl, block.lo, block.hi, pass.dt, kick_h);
      drifted_.publish(me, pass.epoch);
    }
    double waited = 0.0;  // for the other threads, not busy
    pair_pass(pass, block, me, worst, waited);
    gather_pass(pass, block, me, worst, ahead, waited);
    pass_busy_[me] = omp_get_wtime() - busy_from - waited;
    // The grains of this block that left, deactivated after both passes (which read `active`
    // through restrict pointers): the earlier blocks' pair passes, which read these grains as
    // partners, have ended (the gather waited for them); no later block reads them.
    for (const std::uint32_t i : exits_of_[me]) p.active[i] = 0;
  }
  close_force_pass(pass, team_used, worst, ahead);
}

System::ForcePass System::plan_force_pass(double kick_h, bool integrate) {
  const bool split = prm.threads > 1;  // one thread: no split to weigh
  const auto team = static_cast<std::size_t>(prm.threads);
  if (split && (weighed_generation_ != nl.generation || pass_edges_.size() != team + 1 ||
                pass_edges_[team] != p.size() || block_work_.size() != team)) {
    // New lists (a build re-sorts the grains, a checkpoint load replaces them), or a new
    // thread count: the last pass's contacts and blocks no longer match the grains; weigh by
    // the lists alone until a pass ran.
    weigh_blocks();
    weighed_generation_ = nl.generation;
  }
  const BatchKernel kern = batch_kernel_for(prm.pair);
  action_.resize(p.size());  // new entries zero, as the gather leaves them (see action_)
  reaction_.resize(p.size());
  if (split) {
    share_work();
    place_edges();                // this pass's blocks, by the threads' shares of the work
    block_work_.assign(team, 0);  // each thread's in the pass, by this pass's contacts
  } else {
    pass_edges_.assign({0, p.size()});
  }
  pass_busy_.assign(team, 0.0);
  exits_of_.resize(team);
  imports_of_.resize(team);
  pairs_done_.size_for(team);
  drifted_.size_for(team);
  return ForcePass{
      .dt = prm.dt_s,
      .kick_h = kick_h,
      .integrate = integrate,
      .g = gravity.at(t_s - gravity_t0_s),
      .wrap_x = prm.periodic.x.on,
      .wrap_y = prm.periodic.y.on,
      .Lx = prm.periodic.x.length(),
      .Ly = prm.periodic.y.length(),
      .law = &prm.pair,
      .wlaw = &prm.wall,
      .range = prm.pair.cohesion.range_m(),
      .kern = kern,
      .spring_out = kern != BatchKernel::generic,
      .split = split,
      // The next step's largest squared displacement since the build (ahead_), for a step of
      // kick_h * 2 on more than one thread.
      .look_ahead = split && kick_h != 0.0 && prm.fused_steps,
      .watch = prm.watch_exits,
      .side_x = !prm.periodic.x.on,
      .side_y = !prm.periodic.y.on,
      .box = prm.bounds,
      .exit_z = prm.exit_z_m,
      .team = team,
      .epoch = ++force_epoch_,
  };
}

// Pass 1: each pair once (i's own pairs are contiguous). The touching pairs of a run of grains
// are collected into a batch with their inputs (test_pairs, fill_contacts), the contact law
// evaluated on the batch (SIMD across contacts for the linear law: contact_batch.hpp), and the
// results scattered (flush_batch): the force on i summed in pair order; the reaction on j and
// j's torque summed in pair order into j's accumulator where this thread holds all of j's pairs
// (every pair on one thread; on more, all but the grains near a block edge), else parked in
// the pair's slot for the gather to sum in the same order. Bit-identical to evaluating each
// pair in place. The grains' sums, action_ and reaction_, start from the zeros the last gather
// left.
// The block's pairs are walked as one flat run (each grain's pairs are contiguous, the grains
// in order; a pair's i from nl.owner), cut only where the batch fills: a loop per grain over
// its few pairs ends in a mispredicted branch per grain.
// After a drift in this pass, its pairs read only this block's grains up to k_reach (the pairs
// of the grains before rmin_tail[hi]); from there on the later blocks' too, once drifted.
void System::pair_pass(const ForcePass& pass, const Block& block, std::size_t me, double& worst,
                       double& waited) {
  const std::uint32_t* __restrict start = nl.start.data();
  ContactBatch batch;                // this thread's, on its stack (about 30 KB)
  std::uint64_t block_contacts = 0;  // this block's, for the next split (touching per grain)
  const std::uint32_t k_reach = start[std::max<std::size_t>(
      block.lo, std::min<std::size_t>(block.hi, nl.rmin_tail[block.hi]))];
  bool later_drifted = !pass.integrate;
  for (std::uint32_t k = start[block.lo], k_end = start[block.hi]; k < k_end;) {
    if (!later_drifted && k >= k_reach) {
      waited += wait_for_later_drifts(pass, me);
      later_drifted = true;
    }
    if (batch.n == ContactBatch::kCapacity)
      block_contacts += flush_batch(pass, block, batch, worst);
    const std::size_t first = batch.n;
    const std::uint32_t run_end = static_cast<std::uint32_t>(std::min<std::size_t>(
        later_drifted ? k_end : k_reach, k + (ContactBatch::kCapacity - first)));
    const std::size_t end = test_pairs(pass, k, run_end, first, batch);
    fill_contacts(first, end, batch);
    batch.n = end;
    k = run_end;
  }
  block_contacts += flush_batch(pass, block, batch, worst);
  if (pass.split) {  // the block's work by its new contacts (the sum of weight), for the next edges
    const std::uint64_t pairs = start[block.hi] - start[block.lo];
    block_work_[me] =
        kGrainWork * (block.hi - block.lo) + kPairWork * pairs + kContactWork * block_contacts;
  }
  pairs_done_.publish(me, pass.epoch);  // this block's pair slots are written
}

double System::wait_for_later_drifts(const ForcePass& pass, std::size_t me) const {
  const double from = omp_get_wtime();
  for (std::size_t t = me + 1; t < static_cast<std::size_t>(omp_get_num_threads()); ++t) {
    drifted_.wait(t, pass.epoch);
  }
  return omp_get_wtime() - from;
}

// The pairs [k, k_end): each pair's separation is written at the batch's next free place
// (from `e`), which advances only where the pair touches: no branch on the test, which on a
// hopper's bed is true for ~40 % of the listed pairs and would be mispredicted often. Updates
// `touching` (a contact that ended forgets its history); returns the batch's new end.
std::size_t System::test_pairs(const ForcePass& pass, std::uint32_t k, std::uint32_t k_end,
                               std::size_t e, ContactBatch& batch) {
  const double* __restrict x = p.x.data();
  const double* __restrict y = p.y.data();
  const double* __restrict z = p.z.data();
  const double* __restrict rad = p.r.data();
  const std::uint8_t* __restrict active = p.active.data();
  const std::uint32_t* __restrict partner = nl.partner.data();
  const std::uint32_t* __restrict owner = nl.owner.data();
  std::uint8_t* __restrict touching = nl.touching.data();
  Vec3* __restrict spring = nl.xi.data();
  Vec3* m_roll = nl.m_roll.data();
  const bool wrap_x = pass.wrap_x, wrap_y = pass.wrap_y;
  const double Lx = pass.Lx, Ly = pass.Ly, range = pass.range;
  for (; k < k_end; ++k) {
    const std::uint32_t i = owner[k], j = partner[k];
    if ((k & 1U) == 0) {  // an address, not a pointer into the array: it may lie past its end
      __builtin_prefetch(reinterpret_cast<const void*>(
          reinterpret_cast<std::uintptr_t>(spring + k) + kSpringAhead * sizeof(Vec3)));
    }
    Vec3 d{x[i] - x[j], y[i] - y[j], z[i] - z[j]};
    if (wrap_x) d.x = min_image(d.x, Lx);
    if (wrap_y) d.y = min_image(d.y, Ly);
    // `touch`: within the law's reach (in contact, or in a cohesion law's range).
    const double r_reach = (rad[i] + rad[j]) + range;
    const double d2 = dot(d, d);
    const bool touch = (d2 < r_reach * r_reach) & (active[i] != 0) & (active[j] != 0);
    if (touching[k] != static_cast<std::uint8_t>(touch)) {  // rare: a contact starts or ends
      if (!touch) {                                         // it ended: forget its history
        spring[k] = Vec3{};
        m_roll[k] = Vec3{};
      }
      touching[k] = static_cast<std::uint8_t>(touch);
    }
    batch.k[e] = k;
    batch.dx[e] = d.x;
    batch.dy[e] = d.y;
    batch.dz[e] = d.z;
    batch.d2[e] = d2;
    e += touch ? 1U : 0U;
  }
  return e;
}

// The rest of the inputs of the batch's contacts [first, end) (test_pairs wrote their pair
// and separation). i is written here, per contact, not per listed pair.
void System::fill_contacts(std::size_t first, std::size_t end, ContactBatch& batch) const {
  const double* __restrict rad = p.r.data();
  const Particles::Predicted* __restrict pv = p.pv.data();
  const std::uint32_t* __restrict partner = nl.partner.data();
  const std::uint32_t* __restrict owner = nl.owner.data();
  const double* __restrict m_eff = nl.m_eff.data();
  const Vec3* __restrict spring = nl.xi.data();
  for (std::size_t c = first; c < end; ++c) {
    const std::uint32_t kc = batch.k[c];
    const std::uint32_t i = owner[kc], j = partner[kc];
    batch.i[c] = i;
    const Particles::Predicted& u_i = pv[i];
    const Particles::Predicted& u_j = pv[j];
    batch.r_i[c] = rad[i];
    batch.r_j[c] = rad[j];
    batch.m_eff[c] = m_eff[kc];  // from the build (a frozen grain: infinitely heavy)
    batch.vx[c] = u_i.vx - u_j.vx;
    batch.vy[c] = u_i.vy - u_j.vy;
    batch.vz[c] = u_i.vz - u_j.vz;
    batch.wix[c] = u_i.wx;
    batch.wiy[c] = u_i.wy;
    batch.wiz[c] = u_i.wz;
    batch.wjx[c] = u_j.wx;
    batch.wjy[c] = u_j.wy;
    batch.wjz[c] = u_j.wz;
    batch.xix[c] = spring[kc].x;
    batch.xiy[c] = spring[kc].y;
    batch.xiz[c] = spring[kc].z;
  }
}

// Evaluates the law on the batch and scatters its results in the batch's order (pair order):
// onto i's action, and onto j's reaction where this block holds all of j's pairs, else into
// the pair's slots; stores the springs the SIMD kernels return. Empties the batch; returns the
// number of its contacts.
std::uint64_t System::flush_batch(const ForcePass& pass, const Block& block, ContactBatch& batch,
                                  double& worst) {
  const PairHistory hist{nl.xi.data(), nl.m_roll.data()};
  worst = std::max(worst, eval_batch(pass.kern, *pass.law, pass.dt, hist, batch));
  const std::uint32_t* __restrict partner = nl.partner.data();
  const std::uint32_t* __restrict rpos = nl.rpos.data();
  const std::uint32_t* __restrict rmin = nl.rmin.data();
  Vec3* __restrict spring = nl.xi.data();
  Vec3* __restrict pair_f = nl.pair_f.data();
  Vec3* __restrict pair_tj = nl.pair_tj.data();
  Reaction* __restrict action = action_.data();
  Reaction* __restrict reaction = reaction_.data();
  const bool spring_out = pass.spring_out;
  for (std::size_t e = 0; e < batch.n; ++e) {
    const std::uint32_t i = batch.i[e], k = batch.k[e];
    Reaction& ai = action[i];  // in pair order, from the 0 the last gather left
    ai.fx += batch.fx[e];
    ai.fy += batch.fy[e];
    ai.fz += batch.fz[e];
    ai.tx += batch.tix[e];
    ai.ty += batch.tiy[e];
    ai.tz += batch.tiz[e];
    const std::uint32_t j = partner[k];
    if (block.holds_all(rmin, j)) {  // all of j's pairs are this thread's
      Reaction& rj = reaction[j];
      rj.fx -= batch.fx[e];
      rj.fy -= batch.fy[e];
      rj.fz -= batch.fz[e];
      rj.tx += batch.tjx[e];
      rj.ty += batch.tjy[e];
      rj.tz += batch.tjz[e];
    } else {
      const std::uint32_t slot = rpos[k];  // j's gather reads these in sequence
      pair_f[slot] = Vec3{batch.fx[e], batch.fy[e], batch.fz[e]};
      pair_tj[slot] = Vec3{batch.tjx[e], batch.tjy[e], batch.tjz[e]};
    }
    if (spring_out) spring[k] = Vec3{batch.xix[e], batch.xiy[e], batch.xiz[e]};
  }
  const std::uint64_t contacts = batch.n;
  batch.n = 0;
  return contacts;
}

// Pass 2, per grain, on the same block: its pairs as i, plus the reactions from the pairs where
// it is j (summed by pass 1, or here from the slots: the same sum), walls, gravity, the kick.
// First the grains whose reactions this thread summed (holds_all), then, once the threads
// before it have finished their pairs, those with slots to read (the block's first layer): no
// barrier between the passes, so a thread's time in the two is balanced as one (learn_speeds),
// and a grain's lines stay on its core.
void System::gather_pass(const ForcePass& pass, const Block& block, std::size_t me, double& worst,
                         double& ahead, double& waited) {
  // The thread's lists, moved to its stack while they grow: the vectors in exits_of_ share
  // cache lines (as the list build's buffers do).
  std::vector<std::uint32_t> my_exits = std::move(exits_of_[me]);
  my_exits.clear();
  std::vector<std::uint32_t> imports = std::move(imports_of_[me]);  // grains with slots to read
  imports.clear();
  gather_grains(pass, block, true, imports, my_exits, worst, ahead);
  const double wait_from = omp_get_wtime();
  for (std::size_t t = 0; t < me; ++t) pairs_done_.wait(t, pass.epoch);
  waited += omp_get_wtime() - wait_from;
  const std::size_t direct_exits = my_exits.size();
  gather_grains(pass, block, false, imports, my_exits, worst, ahead);
  if (direct_exits != 0 && direct_exits != my_exits.size()) {  // two runs: index order
    std::sort(my_exits.begin(), my_exits.end());
  }
  exits_of_[me] = std::move(my_exits);
  imports_of_[me] = std::move(imports);
}

// The gather of the block's grains whose reactions the pair pass summed (`direct`: those it
// cannot are appended to `imports`, except in the first block, which holds all its grains'
// pairs), or of the grains in `imports` from their slots. The forces and torques, final, go to
// the grains' f and t; then the second half kick (kick_h) and the look-ahead. A grain that
// leaves is appended to `my_exits`.
void System::gather_grains(const ForcePass& pass, const Block& block, bool direct,
                           std::vector<std::uint32_t>& imports,
                           std::vector<std::uint32_t>& my_exits, double& worst_out,
                           double& ahead_out) {
  const double* __restrict x = p.x.data();
  const double* __restrict y = p.y.data();
  const double* __restrict z = p.z.data();
  const double* __restrict rad = p.r.data();
  const Particles::Predicted* __restrict pv = p.pv.data();
  const std::uint8_t* __restrict active = p.active.data();
  const std::uint32_t* __restrict rmin = nl.rmin.data();
  const std::uint8_t* __restrict touching = nl.touching.data();
  const Vec3* __restrict pair_f = nl.pair_f.data();
  const Vec3* __restrict pair_tj = nl.pair_tj.data();
  const std::uint32_t* __restrict rstart = nl.rstart.data();
  const std::uint32_t* __restrict rpair = nl.rpair.data();
  const std::uint32_t* __restrict wstart = nl.wstart.data();
  const double* __restrict x0 = nl.x0.data();
  const double* __restrict y0 = nl.y0.data();
  const double* __restrict z0 = nl.z0.data();
  double* __restrict fx = p.fx.data();
  double* __restrict fy = p.fy.data();
  double* __restrict fz = p.fz.data();
  double* __restrict tx = p.tx.data();
  double* __restrict ty = p.ty.data();
  double* __restrict tz = p.tz.data();
  double* __restrict vx = p.vx.data();
  double* __restrict vy = p.vy.data();
  double* __restrict vz = p.vz.data();
  double* __restrict wx = p.wx.data();
  double* __restrict wy = p.wy.data();
  double* __restrict wz = p.wz.data();
  const double* __restrict mass = p.m.data();
  const double* __restrict inv_m = p.inv_m.data();
  const double* __restrict inv_i = p.inv_i.data();
  WallSlot* __restrict wall_slots = p.walls.data();
  Reaction* __restrict action = action_.data();
  Reaction* __restrict reaction = reaction_.data();
  const Wall* wall_list = walls.data();
  const std::uint16_t* wlist = nl.wlist.data();
  const double dt = pass.dt, kick_h = pass.kick_h;
  const bool look_ahead = pass.look_ahead;
  const bool all_direct = block.lo == 0;  // the first block holds all its grains' pairs
  double worst = worst_out, ahead = ahead_out;
  const std::size_t count = direct ? block.hi - block.lo : imports.size();
  for (std::size_t at = 0; at < count; ++at) {
    const std::size_t i = direct ? block.lo + at : imports[at];
    if (direct && !all_direct && !block.holds_all(rmin, i)) {  // i < hi: rmin[i] < lo
      imports.push_back(static_cast<std::uint32_t>(i));
      continue;
    }
    const Vec3 x_i{x[i], y[i], z[i]};
    if (!active[i]) {  // no contacts: no force, no drift
      fx[i] = fy[i] = fz[i] = 0.0;
      tx[i] = ty[i] = tz[i] = 0.0;
      if (look_ahead) ahead = std::max(ahead, disp2_since(x_i, x0[i], y0[i], z0[i]));
      continue;
    }
    Vec3 r{reaction[i].fx, reaction[i].fy, reaction[i].fz};
    Vec3 rt{reaction[i].tx, reaction[i].ty, reaction[i].tz};
    if (!direct) sum_slots(i, rstart, rpair, touching, pair_f, pair_tj, r, rt);
    Vec3 f = Vec3{action[i].fx, action[i].fy, action[i].fz} + r;
    Vec3 t = Vec3{action[i].tx, action[i].ty, action[i].tz} + rt;
    action[i] = reaction[i] = Reaction{};  // zero for the next pair pass
    const bool leaves = pass.leaves(x_i);
    if (leaves) my_exits.push_back(static_cast<std::uint32_t>(i));
    if (wstart[i] != wstart[i + 1]) {  // (a grain far from the walls skips their inputs)
      add_wall_contacts(wall_list, wlist, wstart[i], wstart[i + 1], wall_slots + i * kWallSlots,
                        x_i, rad[i], mass[i], pv[i], *pass.wlaw, dt, f, t, worst);
    }
    f = f + mass[i] * pass.g;
    fx[i] = f.x;
    fy[i] = f.y;
    fz[i] = f.z;
    tx[i] = t.x;
    ty[i] = t.y;
    tz[i] = t.z;
    if (kick_h != 0.0) {  // the second half kick of velocity Verlet: the forces are final
      const double im = inv_m[i], ii = inv_i[i];
      const Vec3 v{vx[i] + kick_h * f.x * im, vy[i] + kick_h * f.y * im, vz[i] + kick_h * f.z * im};
      vx[i] = v.x;
      vy[i] = v.y;
      vz[i] = v.z;
      wx[i] += kick_h * t.x * ii;
      wy[i] += kick_h * t.y * ii;
      wz[i] += kick_h * t.z * ii;
      if (look_ahead) {  // for the next step's rebuild test; a grain that leaves stays put
        const Vec3 next = leaves ? x_i : drifted(x_i, v, f, im, kick_h, dt);
        ahead = std::max(ahead, disp2_since(next, x0[i], y0[i], z0[i]));
      }
    }
  }
  worst_out = worst;
  ahead_out = ahead;
}

void System::close_force_pass(const ForcePass& pass, std::size_t team_used, double worst,
                              double ahead) {
  if (team_used + 1 != pass_edges_.size()) {  // the blocks were equal parts (own_block)
    pass_edges_.resize(team_used + 1);
    for (std::size_t t = 0; t <= team_used; ++t) pass_edges_[t] = p.size() * t / team_used;
    weighed_generation_ = ~std::uint64_t{0};  // weigh again before the next pass
  } else if (pass.split) {
    learn_speeds();  // the next pass's blocks follow the threads' speeds
  }
  worst_overlap_rel = worst;
  ahead_ = Ahead{pass.look_ahead, ahead, nl.generation, pass.dt};
  exits_.clear();  // the threads' blocks are in index order
  for (const auto& mine : exits_of_) exits_.insert(exits_.end(), mine.begin(), mine.end());
}

double System::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.active[i]) continue;
    e += 0.5 * p.m[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]);
    if (p.inv_i[i] > 0.0) {
      e += 0.5 / p.inv_i[i] * (p.wx[i] * p.wx[i] + p.wy[i] * p.wy[i] + p.wz[i] * p.wz[i]);
    }
  }
  return e;
}

}  // namespace dosekit::dem
