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

struct Block {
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
// The smallest i (0 <= i <= n) with C(i) >= target, where C(i) is the work of the grains
// before i (weight(k) each, at least 1) and C(edge) = at; also C there. A walk from the last
// pass's edge, which moves a few grains a step: a prefix sum of the work over every grain, as
// this once took, ran serially between the passes (2 % of a 2-thread chute step).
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
// prefetch every second pair: a line holds 2.7 springs). Only the contacts' springs are read,
// a quarter of the chute's listed pairs, in ascending order but with gaps the hardware's
// prefetcher does not follow: chute, 1 thread, 1.032x (5 pairs; 32, 64, 256 ahead: 1.035-1.041);
// the hopper, with 40 % in contact, 0.997. Prefetching m* as well: no gain.
constexpr std::uint32_t kSpringAhead = 128;

// Every pass over the grains gives each thread a contiguous block: the force pass's (the
// integration and the gather work on it), so that a grain's arrays stay in one core's caches
// through the step. Handing out chunks to whichever thread is free instead made a grain's
// lines move between the cores each step: on an AMD EPYC guest (docs/performance.md) 2
// threads ran the chute at 1.17-1.27x one thread that way, 1.48x with blocks. No result
// depends on the split.
// The calling thread's block (edges: the first grain of each thread's block, team + 1
// entries), or an equal part of the n grains when the edges are not for this team.
Block owned(const std::vector<std::size_t>& edges, std::size_t n) {
  const auto team = static_cast<std::size_t>(omp_get_num_threads());
  const auto me = static_cast<std::size_t>(omp_get_thread_num());
  if (edges.size() == team + 1 && edges[team] == n) return {edges[me], edges[me + 1]};
  return {n * me / team, n * (me + 1) / team};
}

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
  // Restrict pointers, as in compute_forces.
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
  nl.build(p, walls, prm.skin_m, prm.periodic, prm.bounds, prm.threads);
  ++rebuilds;
}

std::uint64_t System::weight(std::size_t i) const {
  const bool listed = nl.start.size() == p.size() + 1 && nl.touching.size() == nl.partner.size();
  if (!listed) return kGrainWork;  // no list yet: grains alone
  const std::uint32_t k0 = nl.start[i], k1 = nl.start[i + 1];
  std::uint64_t contacts = 0;  // (touching: the pair pass's contacts, or the history's after a build)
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
    if (listed) {  // (weight() grain by grain took 0.29 ms a chute build, serially)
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
  // step, a thread's integration and pairs balanced as one), as on 992 of the chute
  // benchmark's 1,000 steps. The displacement is exact: the lists change on the same steps as
  // when it is measured after the drift. (One thread has nothing to balance: working it out
  // cost the chute 2 %, fused steps gave nothing back.)
  if (prm.fused_steps && ahead_.valid && ahead_.generation == nl.generation && ahead_.dt_s == dt &&
      ahead_.disp2 <= half_skin * half_skin) {
    t_s += dt;
    compute_forces(h, true);
    ++steps;
    ++steps_fused;
    return;
  }
  // Else a pass of its own: first half kick, drift, displacement since the last build (over
  // every grain, as the rebuild test always was) and the velocities predicted to the force
  // time; each thread on its block of the last force pass.
  double disp2 = 0.0;
  const std::size_t n = p.size();
#pragma omp parallel num_threads(prm.threads) reduction(max : disp2)
  {
    const Block own = owned(pass_edges_, n);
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

void System::compute_forces(double kick_h, bool integrate) {
  const double dt = prm.dt_s;
  const Vec3 g = gravity.at(t_s - gravity_t0_s);
  const bool wrap_x = prm.periodic.x.on, wrap_y = prm.periodic.y.on;
  const double Lx = prm.periodic.x.length(), Ly = prm.periodic.y.length();
  Particles& q = p;
  NeighborList& list = nl;
  const ContactModel& law = prm.pair;
  const ContactModel& wlaw = prm.wall;
  double worst = worst_overlap_rel;
  const bool split = prm.threads > 1;  // one thread: no split to weigh
  const auto team = static_cast<std::size_t>(prm.threads);
  if (split && (weighed_generation_ != list.generation ||
                pass_edges_.size() != team + 1 || pass_edges_[team] != q.size() ||
                block_work_.size() != team)) {
    // New lists (a build re-sorts the grains, a checkpoint load replaces them), or a new
    // thread count: the last pass's contacts and blocks no longer match the grains; weigh by
    // the lists alone until a pass ran.
    weigh_blocks();
    weighed_generation_ = list.generation;
  }

  // The hot loops read the arrays through restrict pointers taken once per thread: through
  // the std::vector members the compiler must reload every array's address after each store
  // (it cannot prove a store leaves the vectors themselves alone). Same arithmetic.

  // Pass 1: each pair once (i's own pairs are contiguous). The touching pairs of a run of
  // grains are collected into a batch with their inputs, the contact law evaluated on the
  // batch (SIMD across contacts for the linear law: contact_batch.hpp), and the results
  // scattered: the force on i summed in pair order; the reaction on j and j's torque summed in
  // pair order into j's accumulator where this thread holds all of j's pairs (every pair on
  // one thread; on more, all but the grains near a block edge), else parked in the pair's
  // slot for pass 2 to sum in the same order. Bit-identical to evaluating each pair in place.
  const BatchKernel kern = batch_kernel_for(law);
  const bool spring_out = kern != BatchKernel::generic;  // SIMD kernels return the spring
  action_.resize(q.size());  // new entries zero, as the gather leaves them (see action_)
  reaction_.resize(q.size());
  if (split) {
    share_work();
    place_edges();                // this pass's blocks, by the threads' shares of the work
    block_work_.assign(team, 0);  // each thread's below, by this pass's contacts
  } else {
    pass_edges_.assign({0, q.size()});
  }
  pass_busy_.assign(team, 0.0);
  std::size_t team_used = team;
  const std::vector<Wall>& wall_list = walls;
  exits_of_.resize(team);
  imports_of_.resize(team);
  const bool watch = prm.watch_exits;
  const Bounds box = prm.bounds;
  const bool side_x = !prm.periodic.x.on, side_y = !prm.periodic.y.on;
  const std::uint64_t epoch = ++force_epoch_;
  pairs_done_.size_for(team);
  drifted_.size_for(team);
  // The next step's largest squared displacement since the build (ahead_), for a step of
  // kick_h * 2 on more than one thread.
  const bool look_ahead = split && kick_h != 0.0 && prm.fused_steps;
  double ahead = 0.0;
#pragma omp parallel num_threads(prm.threads) reduction(max : worst, ahead)
  {
    const double busy_from = omp_get_wtime();
    // This pass's block (place_edges), or an equal part where the team is not the one it was
    // planned for (a nested region, a thread limit): then the next pass is told below.
    const Block block = owned(pass_edges_, q.size());
    const auto me = static_cast<std::size_t>(omp_get_thread_num());
    if (omp_get_thread_num() == 0) team_used = static_cast<std::size_t>(omp_get_num_threads());
    if (integrate) {  // the step's drift of this block, then the pass reads its positions
      integrate_block<false>(q, list, block.lo, block.hi, dt, kick_h);
      drifted_.publish(me, epoch);
    }
    {  // (a scope of its own: its restrict pointers are valid from here, after the drift)
      const double* __restrict x = q.x.data();
      const double* __restrict y = q.y.data();
      const double* __restrict z = q.z.data();
      const double* __restrict rad = q.r.data();
      const Particles::Predicted* __restrict pv = q.pv.data();
      const std::uint8_t* __restrict active = q.active.data();
      const std::uint32_t* __restrict start = list.start.data();
      const std::uint32_t* __restrict partner = list.partner.data();
      const std::uint32_t* __restrict owner = list.owner.data();
      const std::uint32_t* __restrict rpos = list.rpos.data();
      const std::uint32_t* __restrict rmin = list.rmin.data();
      const double* __restrict m_eff = list.m_eff.data();
      std::uint8_t* __restrict touching = list.touching.data();
      Vec3* __restrict spring = list.xi.data();
      const PairHistory hist{spring, list.m_roll.data()};
      Vec3* __restrict pair_f = list.pair_f.data();
      Vec3* __restrict pair_tj = list.pair_tj.data();
      Reaction* __restrict action = action_.data();
      Reaction* __restrict reaction = reaction_.data();
      ContactBatch batch;  // this thread's, on its stack (about 30 KB)
      std::uint64_t block_contacts = 0;  // this block's, for the next split (touching per grain)
      auto flush = [&] {
        worst = std::max(worst, eval_batch(kern, law, dt, hist, batch));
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
        block_contacts += batch.n;
        batch.n = 0;
      };
      // (The grains' sums, action and reaction, start from the zeros the last gather left.)
      // The block's pairs as one flat run (each grain's pairs are contiguous, the grains in
      // order; a pair's i from list.owner), cut only where the batch fills: loops per grain over
      // its 3-7 pairs ended in a mispredicted branch per grain, twice (the test, the contacts'
      // inputs); flat, one thread: chute 1.21x, hopper 1.11x. First every pair's separation is
      // written at the batch's next free place, which advances only where the pair touches: no
      // branch on the test, which on a hopper's bed is true for ~40 % of the listed pairs and
      // was mispredicted often (branch-free: hopper 1.19x one thread, chute unchanged); then
      // the contacts among them get the rest of their inputs.
      // After a drift in this pass, its pairs read only this block's grains up to k_reach (the
      // pairs of the grains before rmin_tail[hi]); from there on the later blocks' too, once
      // drifted.
      const std::uint32_t k_reach = start[std::max<std::size_t>(
          block.lo, std::min<std::size_t>(block.hi, list.rmin_tail[block.hi]))];
      bool later_drifted = !integrate;
      double waited = 0.0;  // for the other threads, not busy
      for (std::uint32_t k = start[block.lo], k_end = start[block.hi]; k < k_end;) {
        if (!later_drifted && k >= k_reach) {
          const double wait_from = omp_get_wtime();
          for (std::size_t t = me + 1; t < static_cast<std::size_t>(omp_get_num_threads()); ++t) {
            drifted_.wait(t, epoch);
          }
          waited += omp_get_wtime() - wait_from;
          later_drifted = true;
        }
        if (batch.n == ContactBatch::kCapacity) flush();
        const std::size_t first = batch.n;
        const std::uint32_t run_end = static_cast<std::uint32_t>(std::min<std::size_t>(
            later_drifted ? k_end : k_reach, k + (ContactBatch::kCapacity - first)));
        std::size_t e = first;
        for (; k < run_end; ++k) {
          const std::uint32_t i = owner[k], j = partner[k];
          if ((k & 1U) == 0) {  // an address, not a pointer into the array: it may lie past its end
            __builtin_prefetch(reinterpret_cast<const void*>(
                reinterpret_cast<std::uintptr_t>(spring + k) + kSpringAhead * sizeof(Vec3)));
          }
          Vec3 d{x[i] - x[j], y[i] - y[j], z[i] - z[j]};
          if (wrap_x) d.x = min_image(d.x, Lx);
          if (wrap_y) d.y = min_image(d.y, Ly);
          const double r_sum = rad[i] + rad[j];
          const double d2 = dot(d, d);
          const bool touch = (d2 < r_sum * r_sum) & (active[i] != 0) & (active[j] != 0);
          if (touching[k] != static_cast<std::uint8_t>(touch)) {  // rare: a contact starts or ends
            if (!touch) {                                         // it ended: forget its history
              spring[k] = Vec3{};
              hist.m_roll[k] = Vec3{};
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
        for (std::size_t c = first; c < e; ++c) {
          const std::uint32_t kc = batch.k[c];
          const std::uint32_t i = owner[kc], j = partner[kc];  // (i written per listed pair above
          batch.i[c] = i;                                      // cost the chute 3 %)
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
        batch.n = e;
      }
      flush();
      if (split) {  // the block's work by its new contacts (the sum of weight), for the next edges
        const std::uint64_t pairs = start[block.hi] - start[block.lo];
        block_work_[me] =
            kGrainWork * (block.hi - block.lo) + kPairWork * pairs + kContactWork * block_contacts;
      }
      pairs_done_.publish(me, epoch);  // this block's pair slots are written

      // Pass 2, per grain, on the same block: its pairs as i, plus the reactions from the pairs
      // where it is j (summed by pass 1, or here from the slots: the same sum), walls, gravity,
      // the kick. First the grains whose reactions this thread summed (holds_all), then, once
      // the threads before it have finished their pairs, those with slots to read (the block's
      // first layer): no barrier between the passes, so a thread's time in the two is balanced
      // as one (learn_speeds), and a grain's lines stay on its core.
      const std::uint32_t* __restrict rstart = list.rstart.data();
      const std::uint32_t* __restrict rpair = list.rpair.data();
      const std::uint32_t* __restrict wstart = list.wstart.data();
      const double* __restrict x0 = list.x0.data();
      const double* __restrict y0 = list.y0.data();
      const double* __restrict z0 = list.z0.data();
      double* __restrict fx = q.fx.data();
      double* __restrict fy = q.fy.data();
      double* __restrict fz = q.fz.data();
      double* __restrict tx = q.tx.data();
      double* __restrict ty = q.ty.data();
      double* __restrict tz = q.tz.data();
      double* __restrict vx = q.vx.data();
      double* __restrict vy = q.vy.data();
      double* __restrict vz = q.vz.data();
      double* __restrict wx = q.wx.data();
      double* __restrict wy = q.wy.data();
      double* __restrict wz = q.wz.data();
      const double* __restrict mass = q.m.data();
      const double* __restrict inv_m = q.inv_m.data();
      const double* __restrict inv_i = q.inv_i.data();
      WallSlot* __restrict wall_slots = q.walls.data();
      std::vector<std::uint32_t> my_exits = std::move(exits_of_[me]);  // on this stack: the
      my_exits.clear();  // vectors in exits_of_ share cache lines (cf. the list build's buffers)
      std::vector<std::uint32_t> imports = std::move(imports_of_[me]);  // slots to read
      imports.clear();
      const bool all_direct = block.lo == 0;  // the first block holds all its grains' pairs
      std::size_t direct_exits = 0;
      for (int phase = 0; phase < 2; ++phase) {
        if (phase == 1) {  // the grains with slots to read, once their writers are done
          const double wait_from = omp_get_wtime();
          for (std::size_t t = 0; t < me; ++t) pairs_done_.wait(t, epoch);
          waited += omp_get_wtime() - wait_from;
          direct_exits = my_exits.size();
        }
        const std::size_t count = phase == 0 ? block.hi - block.lo : imports.size();
        for (std::size_t at = 0; at < count; ++at) {
          const std::size_t i = phase == 0 ? block.lo + at : imports[at];
          const bool direct = phase == 0;
          if (direct && !all_direct && !block.holds_all(rmin, i)) {  // i < hi: rmin[i] < lo
            imports.push_back(static_cast<std::uint32_t>(i));
            continue;
          }
          if (!active[i]) {  // no contacts: no force, no drift
            fx[i] = fy[i] = fz[i] = 0.0;
            tx[i] = ty[i] = tz[i] = 0.0;
            if (look_ahead) {
              const double dx = x[i] - x0[i], dy = y[i] - y0[i], dz = z[i] - z0[i];
              ahead = std::max(ahead, dx * dx + dy * dy + dz * dz);
            }
            continue;
          }
          Vec3 r{reaction[i].fx, reaction[i].fy, reaction[i].fz};
          Vec3 rt{reaction[i].tx, reaction[i].ty, reaction[i].tz};
          if (!direct) {
            r = rt = Vec3{};
            for (std::uint32_t k = rstart[i]; k < rstart[i + 1]; ++k) {
              if (!touching[rpair[k]]) continue;
              r = r - pair_f[k];
              rt = rt + pair_tj[k];
            }
          }
          Vec3 f = Vec3{action[i].fx, action[i].fy, action[i].fz} + r;
          Vec3 t = Vec3{action[i].tx, action[i].ty, action[i].tz} + rt;
          action[i] = reaction[i] = Reaction{};  // zero for the next pair pass
          const Vec3 x_i{x[i], y[i], z[i]};
          const bool leaves = watch && (x_i.z < prm.exit_z_m || x_i.z > box.hi.z ||
                                        (side_x && (x_i.x < box.lo.x || x_i.x > box.hi.x)) ||
                                        (side_y && (x_i.y < box.lo.y || x_i.y > box.hi.y)));
          if (leaves) my_exits.push_back(static_cast<std::uint32_t>(i));
          const double r_i = rad[i];
          WallSlot* slots = wall_slots + i * kWallSlots;
          for (std::uint32_t k = wstart[i]; k < wstart[i + 1]; ++k) {
            const int w = list.wlist[k];
            Vec3 c;
            bool wall_touch = wall_list[static_cast<std::size_t>(w)].closest_point(x_i, c);
            Vec3 d = x_i - c;
            const double d2 = dot(d, d);
            wall_touch = wall_touch && d2 < r_i * r_i && d2 > 0.0;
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
              if (slot == nullptr) continue;  // more than kWallSlots walls at once: ignore extra
              slot->wall = w;
            }
            const double dist = std::sqrt(d2);
            const Vec3 nrm = (1.0 / dist) * d;
            const double overlap = r_i - dist;
            worst = std::max(worst, overlap / (2.0 * r_i));
            ContactHistory h{{slot->xi[0], slot->xi[1], slot->xi[2]},
                             {slot->m_roll[0], slot->m_roll[1], slot->m_roll[2]}};
            const Vec3 v_i{pv[i].vx, pv[i].vy, pv[i].vz};
            const Vec3 w_i{pv[i].wx, pv[i].wy, pv[i].wz};
            const ContactOut o =
                wlaw.eval(nrm, overlap, r_i, 0.0, mass[i], r_i, v_i, w_i, Vec3{}, dt, h);
            slot->xi[0] = h.xi.x;
            slot->xi[1] = h.xi.y;
            slot->xi[2] = h.xi.z;
            slot->m_roll[0] = h.m_roll.x;
            slot->m_roll[1] = h.m_roll.y;
            slot->m_roll[2] = h.m_roll.z;
            f = f + o.f;
            t = t + o.t_i;
          }
          f = f + mass[i] * g;
          fx[i] = f.x;
          fy[i] = f.y;
          fz[i] = f.z;
          tx[i] = t.x;
          ty[i] = t.y;
          tz[i] = t.z;
          if (kick_h != 0.0) {
            // The second half kick of velocity Verlet (the grain's forces are final), and, to
            // look ahead, where the next step's first half kick and drift will put the grain
            // (integrate_block's arithmetic: the same bits), for that step's rebuild test.
            const double im = inv_m[i], ii = inv_i[i];
            const Vec3 v{vx[i] + kick_h * f.x * im, vy[i] + kick_h * f.y * im,
                         vz[i] + kick_h * f.z * im};
            vx[i] = v.x;
            vy[i] = v.y;
            vz[i] = v.z;
            wx[i] += kick_h * t.x * ii;
            wy[i] += kick_h * t.y * ii;
            wz[i] += kick_h * t.z * ii;
            if (look_ahead) {
              Vec3 next = x_i;  // a grain that leaves stays (deactivated below)
              if (!leaves) {
                next = Vec3{x_i.x + dt * (v.x + kick_h * f.x * im),
                            x_i.y + dt * (v.y + kick_h * f.y * im),
                            x_i.z + dt * (v.z + kick_h * f.z * im)};
              }
              const double dx = next.x - x0[i], dy = next.y - y0[i], dz = next.z - z0[i];
              ahead = std::max(ahead, dx * dx + dy * dy + dz * dz);
            }
          }
        }
      }
      if (direct_exits != 0 && direct_exits != my_exits.size()) {  // two runs: index order
        std::sort(my_exits.begin(), my_exits.end());
      }
      exits_of_[me] = std::move(my_exits);
      imports_of_[me] = std::move(imports);
      pass_busy_[me] = omp_get_wtime() - busy_from - waited;
    }
    // The grains of this block that left, deactivated (after the scope of the pass's restrict
    // pointers, which read `active`): no other thread reads them in this pass.
    for (const std::uint32_t i : exits_of_[me]) q.active[i] = 0;
  }
  if (team_used + 1 != pass_edges_.size()) {  // the blocks were equal parts (owned)
    pass_edges_.resize(team_used + 1);
    for (std::size_t t = 0; t <= team_used; ++t) pass_edges_[t] = q.size() * t / team_used;
    weighed_generation_ = ~std::uint64_t{0};  // weigh again before the next pass
  } else if (split) {
    learn_speeds();  // the next pass's blocks follow the threads' speeds
  }
  worst_overlap_rel = worst;
  ahead_ = Ahead{look_ahead, ahead, list.generation, dt};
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
