#include "dosekit/dem/engine/neighbor_list.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>

#include <omp.h>

namespace dosekit::dem {

namespace {

bool nonzero(const ContactHistory& h) {
  return h.xi.x != 0.0 || h.xi.y != 0.0 || h.xi.z != 0.0 || h.m_roll.x != 0.0 ||
         h.m_roll.y != 0.0 || h.m_roll.z != 0.0;
}

// Sizes a per-pair array to n, with a quarter to spare when it must grow. The pair count of a
// flowing bed drifts up and down between builds: an array that grew to each new maximum exactly
// would be reallocated at each, and its fresh pages faulted in. Then fills it with `value`, or
// leaves what it held where every entry is written anyway.
template <class T>
void fit(std::vector<T>& v, std::size_t n) {
  if (n > v.capacity()) v.reserve(n + n / 4);
  v.resize(n);
}
// Gives v (whose contents are spent) room for n with a quarter to spare, as fit would, its
// pages written; a v with the room already is left as it is.
template <class T>
void spare(std::vector<T>& v, std::size_t n) {
  if (n <= v.capacity()) return;
  v.clear();
  v.reserve(n + n / 4);
  v.resize(v.capacity());  // (writes each page once)
}
template <class T>
void fit(std::vector<T>& v, std::size_t n, const T& value) {
  fit(v, n);
  std::fill(v.begin(), v.end(), value);
}

struct Grid {
  double lo[3];
  double inv_c[3];
  int n[3];
  /// The axes from the slowest-varying in the cell order to the fastest (cell_order).
  int slow = 2, mid = 1, fast = 0;
  [[nodiscard]] int cell_of(double v, int axis) const {
    int c = static_cast<int>(std::floor((v - lo[axis]) * inv_c[axis]));
    return std::clamp(c, 0, n[axis] - 1);
  }
  [[nodiscard]] std::uint32_t index(const int c[3]) const {
    const auto at = [&](int a) { return static_cast<std::size_t>(c[a]); };
    const auto count = [&](int a) { return static_cast<std::size_t>(n[a]); };
    return static_cast<std::uint32_t>((at(slow) * count(mid) + at(mid)) * count(fast) + at(fast));
  }
};

// The order of the cells, by the axes' place in it (Grid::slow, mid, fast). A thread's block of
// grains in the pair pass is a run of them, so a slab across the slowest axis; what it shares
// with the next block (the partners it reads, the reactions it leaves) lies in the slab's face,
// as do a grain's partners j > i, a face's worth of grains ahead of it in memory. So the slowest
// axis is the one the grains span furthest, where the faces are smallest: z, unless x or y
// spans 1.25x as far (a hopper's bed is wider than it is tall, 34 x 34 x 15 mm for the fig8 bed:
// a slab across x has 0.4x the face of one across z); a periodic axis counts half, a slab of it
// having two faces (the wrap). The margin keeps a bed near a tie from changing its order at every
// build. The fastest is z when it is not the slowest (never periodic), else x. A function of the
// grains' positions only: the same order on any thread count, and after a resume.
void cell_order(Grid& g, const Particles& p, const Periodic& per) {
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.active[i]) continue;
    const double c[3] = {p.x[i], p.y[i], p.z[i]};
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], c[a]), hi[a] = std::max(hi[a], c[a]);
  }
  g.slow = 2, g.mid = 1, g.fast = 0;
  if (!(hi[2] >= lo[2])) return;  // no active grain
  const double span_x = (hi[0] - lo[0]) / (per.x.on ? 2.0 : 1.0);
  const double span_y = (hi[1] - lo[1]) / (per.y.on ? 2.0 : 1.0);
  const int wide = span_y > 1.25 * span_x ? 1 : 0;
  if (std::max(span_x, span_y) > 1.25 * (hi[2] - lo[2])) {
    g.slow = wide, g.mid = 1 - wide, g.fast = 2;
  }
}

// The build's steps, in the order build() runs them.

// Step 1: wraps the coordinates along a periodic axis into [lo, hi).
void wrap_axis(std::vector<double>& c, const PeriodicAxis& ax) {
  if (!ax.on) return;
  const double L = ax.length();
  for (double& v : c) {
    if (v < ax.lo || v >= ax.hi) {
      v = ax.lo + std::fmod(v - ax.lo, L);
      if (v < ax.lo) v += L;
      if (v >= ax.hi) v = ax.lo;
    }
  }
}

// Step 1: the grid of cells over the bounds (a periodic axis spans its cell), each cell at
// least the list's cut-off 2 r_max + skin wide, so that a grain's partners lie in the 27 cells
// around its own. Throws where a periodic axis holds fewer than 3 cells (then the minimum
// image would not be unique within the cut-off).
Grid grid_over(const Particles& p, double skin, const Periodic& per, const Bounds& bounds) {
  double r_max = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) r_max = std::max(r_max, p.r[i]);
  const double cut = 2.0 * r_max + skin;
  Grid g{};
  const double lo[3] = {per.x.on ? per.x.lo : bounds.lo.x, per.y.on ? per.y.lo : bounds.lo.y,
                        bounds.lo.z};
  const double hi[3] = {per.x.on ? per.x.hi : bounds.hi.x, per.y.on ? per.y.hi : bounds.hi.y,
                        bounds.hi.z};
  for (int a = 0; a < 3; ++a) {
    g.lo[a] = lo[a];
    const double span = hi[a] - lo[a];
    g.n[a] = std::max(1, static_cast<int>(std::floor(span / cut)));
    g.inv_c[a] = g.n[a] / span;
  }
  if ((per.x.on && g.n[0] < 3) || (per.y.on && g.n[1] < 3)) {
    throw std::invalid_argument(
        "periodic length must hold at least 3 neighbour cells (2 r_max + skin each)");
  }
  return g;
}

// The active grains in cell order: order[k] is the old index of the k-th, cell[k] its cell;
// cell_start[c] the first grain of cell c (n_cells + 1 entries).
struct CellSort {
  std::vector<std::uint32_t> cell, cell_start, order;
};

// Step 3: the cell of each active grain, then a counting sort (stable) into cell order
// (cell_order); reorders the grains (dropping the inactive ones).
CellSort sort_into_cells(Particles& p, Grid& g, const Periodic& per, int threads) {
  cell_order(g, p, per);
  const std::size_t n_old = p.size();
  const std::size_t n_cells = static_cast<std::size_t>(g.n[0]) * static_cast<std::size_t>(g.n[1]) *
                              static_cast<std::size_t>(g.n[2]);
  CellSort s;
  std::vector<std::uint32_t>& cell = s.cell;
  std::vector<std::uint32_t>& cell_start = s.cell_start;
  cell.resize(n_old);
  cell_start.assign(n_cells + 1, 0);
  const long long n_old_ll = static_cast<long long>(n_old);
#pragma omp parallel for num_threads(threads) schedule(static)
  for (long long ii = 0; ii < n_old_ll; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    if (!p.active[i]) continue;
    const int c[3] = {g.cell_of(p.x[i], 0), g.cell_of(p.y[i], 1), g.cell_of(p.z[i], 2)};
    cell[i] = g.index(c);
  }
  for (std::size_t i = 0; i < n_old; ++i) {
    if (p.active[i]) ++cell_start[cell[i] + 1];
  }
  for (std::size_t c = 0; c < n_cells; ++c) cell_start[c + 1] += cell_start[c];
  const std::size_t n = cell_start[n_cells];
  s.order.resize(n);
  {
    std::vector<std::uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t i = 0; i < n_old; ++i) {
      if (p.active[i]) s.order[fill[cell[i]]++] = static_cast<std::uint32_t>(i);
    }
    std::vector<std::uint32_t> new_cell(n);
    for (std::size_t k = 0; k < n; ++k) new_cell[k] = cell[s.order[k]];
    cell.swap(new_cell);
  }
  p.reorder(s.order, threads);
  return s;
}

// The three neighbour cells of cell c along one axis of `count` cells (wrapped on a periodic
// axis, clipped otherwise); returns how many.
int cells_along(int c, int count, bool periodic, int out[3]) {
  int k = 0;
  for (int dc = -1; dc <= 1; ++dc) {
    int cc = c + dc;
    if (periodic)
      cc = (cc + count) % count;
    else if (cc < 0 || cc >= count)
      continue;
    out[k++] = cc;
  }
  return k;
}

// The runs of neighbour cells of cell c along the fastest axis (nf cells) that lie next to
// each other in memory: one, or two where a periodic axis wraps ({n-1} and {0, 1}, say), as
// [first, last] pairs; returns how many.
int runs_along_fast(int c, int nf, bool wrap_fast, int out[4]) {
  if (wrap_fast && nf >= 3 && (c == 0 || c == nf - 1)) {
    if (c == 0) {
      out[0] = 0, out[1] = 1, out[2] = nf - 1, out[3] = nf - 1;
    } else {
      out[0] = 0, out[1] = 0, out[2] = nf - 2, out[3] = nf - 1;
    }
    return 2;
  }
  out[0] = std::max(0, c - 1);
  out[1] = std::min(nf - 1, c + 1);
  return 1;
}

// Step 4's search of one grain's partners, over the grains in cell order.
struct PairSearch {
  const Particles& p;
  const CellSort& cells;
  const Grid& g;
  const Periodic& per;
  double skin;

  // Appends to `out` the grains j > i within r_i + r_j + skin of grain i (not two frozen
  // ones), from the 27 cells around i's, in ascending cell order along each run. The grains
  // are in cell order, so a run of cells along the fastest axis is a run of grains, and j > i
  // is the part of it after i. Each candidate is written at the end of `out`, which advances
  // only where it is a partner: no branch on the test, nor a loop per cell (1-2 grains each),
  // whose ends would be mispredicted.
  void visit(std::size_t i, std::vector<std::uint32_t>& out) const {
    const int n_slow = g.n[g.slow], n_mid = g.n[g.mid], n_fast = g.n[g.fast];
    const bool wrap_x = per.x.on, wrap_y = per.y.on;
    const bool wraps[3] = {wrap_x, wrap_y, false};
    const double Lx = per.x.length(), Ly = per.y.length();
    const std::uint32_t c = cells.cell[i];
    const auto nf = static_cast<std::uint32_t>(n_fast), nm = static_cast<std::uint32_t>(n_mid);
    const int c_fast = static_cast<int>(c % nf);
    const int c_mid = static_cast<int>((c / nf) % nm);
    const int c_slow = static_cast<int>(c / (nf * nm));
    int slows[3], mids[3], runs[4];
    const int slow_count = cells_along(c_slow, n_slow, wraps[g.slow], slows);
    const int mid_count = cells_along(c_mid, n_mid, wraps[g.mid], mids);
    const int run_count = runs_along_fast(c_fast, n_fast, wraps[g.fast], runs);
    const bool frozen_i = p.inv_m[i] == 0.0;
    // The arrays through plain pointers, i's coordinates in registers: through the vectors
    // the compiler reloads them after every store.
    const double* __restrict px = p.x.data();
    const double* __restrict py = p.y.data();
    const double* __restrict pz = p.z.data();
    const double* __restrict pr = p.r.data();
    const double* __restrict pinv_m = p.inv_m.data();
    const std::uint32_t* __restrict cstart = cells.cell_start.data();
    const double x_i = px[i], y_i = py[i], z_i = pz[i], r_i = pr[i];
    for (int ks = 0; ks < slow_count; ++ks) {
      for (int km = 0; km < mid_count; ++km) {
        const auto row = (static_cast<std::size_t>(slows[ks]) * static_cast<std::size_t>(n_mid) +
                          static_cast<std::size_t>(mids[km])) *
                         static_cast<std::size_t>(n_fast);
        for (int run = 0; run < run_count; ++run) {
          const std::uint32_t j0 = std::max(static_cast<std::uint32_t>(i) + 1,
                                            cstart[row + static_cast<std::size_t>(runs[2 * run])]);
          const std::uint32_t j1 = cstart[row + static_cast<std::size_t>(runs[2 * run + 1]) + 1];
          if (j0 >= j1) continue;
          std::size_t m = out.size();
          out.resize(m + (j1 - j0));  // room for every candidate; cut back below
          std::uint32_t* __restrict slot = out.data();
          for (std::uint32_t j = j0; j < j1; ++j) {
            double dxv = x_i - px[j];
            if (wrap_x) dxv = min_image(dxv, Lx);
            double dyv = y_i - py[j];
            if (wrap_y) dyv = min_image(dyv, Ly);
            const double dz = z_i - pz[j];
            const double rc = r_i + pr[j] + skin;  // (r_i + r_j) + skin, in this order
            const bool near = dxv * dxv + dyv * dyv + dz * dz < rc * rc;
            const bool both_frozen = frozen_i & (pinv_m[j] == 0.0);  // never interact
            slot[m] = j;
            m += (near & !both_frozen) ? 1U : 0U;
          }
          out.resize(m);
        }
      }
    }
  }
};

// Step 4: the half list (start, partner), j > i within r_i + r_j + skin. One visit per grain:
// each thread lists the partners of a contiguous block of grains into its own buffer of
// `found` (ascending within a grain's list: a fixed order, and the next build's history search
// needs it), then the buffers are copied into place. (Counting first and visiting again to
// fill would do the distance tests twice.)
void list_pairs(const PairSearch& search, std::size_t n, int threads,
                std::vector<std::vector<std::uint32_t>>& found, std::vector<std::uint32_t>& start,
                std::vector<std::uint32_t>& partner) {
  start.assign(n + 1, 0);
  found.resize(static_cast<std::size_t>(threads));
  for (auto& f : found) f.clear();  // (moving a vector keeps its capacity)
#pragma omp parallel num_threads(threads)
  {
    const auto team = static_cast<std::size_t>(omp_get_num_threads());
    const auto me = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t first_i = n * me / team, end_i = n * (me + 1) / team;
    // The buffer is moved out to this thread's stack while it grows: the vectors in `found`
    // lie side by side, and each resize writes the vector's end, so two threads appending to
    // their own buffers in place would write to one cache line all the time.
    std::vector<std::uint32_t> mine = std::move(found[me]);
    for (std::size_t i = first_i; i < end_i; ++i) {
      const std::size_t first = mine.size();
      search.visit(i, mine);
      std::sort(mine.begin() + static_cast<std::ptrdiff_t>(first), mine.end());
      start[i + 1] = static_cast<std::uint32_t>(mine.size() - first);
    }
#pragma omp barrier
#pragma omp single
    {
      for (std::size_t i = 0; i < n; ++i) start[i + 1] += start[i];
      fit(partner, start[n]);
    }
    std::copy(mine.begin(), mine.end(), partner.begin() + start[first_i]);
    found[me] = std::move(mine);  // back, for its capacity
  }
}

// Step 5: the reverse CSR (rstart, rpair: the pairs where the grain is j), in ascending pair
// order.
void list_reverse(const std::vector<std::uint32_t>& partner, std::size_t n,
                  std::vector<std::uint32_t>& rstart, std::vector<std::uint32_t>& rpair) {
  rstart.assign(n + 1, 0);
  for (std::uint32_t j : partner) ++rstart[j + 1];
  for (std::size_t i = 0; i < n; ++i) rstart[i + 1] += rstart[i];
  fit(rpair, partner.size(), std::uint32_t{0});
  std::vector<std::uint32_t> fill(rstart.begin(), rstart.end() - 1);
  for (std::size_t k = 0; k < partner.size(); ++k) {
    rpair[fill[partner[k]]++] = static_cast<std::uint32_t>(k);
  }
}

// Step 7: the walls within reach (r + skin) of each grain (wstart, wlist), each thread a block
// of grains into its own buffer of `wfound` (as in step 4); frees the grains' wall slots of
// walls out of reach. A wall's closest point lies in its plane, so a grain further than its
// reach from the plane is out of it: that test first (a polygon's closest point costs far
// more). The margin makes it exact: a wall it skips fails the test below too.
void list_walls(Particles& p, const std::vector<Wall>& walls, double skin, int threads,
                std::vector<std::vector<std::uint16_t>>& wfound, std::vector<std::uint32_t>& wstart,
                std::vector<std::uint16_t>& wlist) {
  const std::size_t n = p.size();
  wstart.assign(n + 1, 0);
  wfound.resize(static_cast<std::size_t>(threads));
#pragma omp parallel num_threads(threads)
  {
    const auto team = static_cast<std::size_t>(omp_get_num_threads());
    const auto me = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t first_i = n * me / team, end_i = n * (me + 1) / team;
    std::vector<std::uint16_t> mine = std::move(wfound[me]);  // on this stack, as in step 4
    mine.clear();
    for (std::size_t i = first_i; i < end_i; ++i) {
      const std::size_t first = mine.size();
      const Vec3 pos{p.x[i], p.y[i], p.z[i]};
      const double reach = p.r[i] + skin;
      for (std::size_t w = 0; w < walls.size(); ++w) {
        const Wall& wall = walls[w];
        if (std::fabs(dot(pos - wall.point, wall.normal)) > reach * (1.0 + 1e-9)) continue;
        Vec3 c;
        if (!wall.closest_point(pos, c)) continue;
        const Vec3 d = pos - c;
        if (dot(d, d) < reach * reach) mine.push_back(static_cast<std::uint16_t>(w));
      }
      wstart[i + 1] = static_cast<std::uint32_t>(mine.size() - first);
      for (std::size_t s = 0; s < kWallSlots; ++s) {
        WallSlot& slot = p.walls[i * kWallSlots + s];
        if (slot.wall < 0) continue;
        bool near = false;
        for (std::size_t k = first; k < mine.size(); ++k) near = near || mine[k] == slot.wall;
        if (!near) slot = WallSlot{};
      }
    }
#pragma omp barrier
#pragma omp single
    {
      for (std::size_t i = 0; i < n; ++i) wstart[i + 1] += wstart[i];
      wlist.resize(wstart[n]);
    }
    std::copy(mine.begin(), mine.end(), wlist.begin() + wstart[first_i]);
    wfound[me] = std::move(mine);
  }
}

}  // namespace

void NeighborList::build(Particles& p, const std::vector<Wall>& walls, double skin,
                         const Periodic& per, const Bounds& bounds, int threads) {
  // 1. Wrap periodic coordinates; the grid over the bounds (may throw).
  wrap_axis(p.x, per.x);
  wrap_axis(p.y, per.y);
  Grid g = grid_over(p, skin, per, bounds);
  // 2. The old lists, kept to carry the history of live contacts over (step 6); taken only
  // now, past the grid's check, so that a refused build leaves the lists as they were.
  take_old_lists();
  // 3. Cell of each active grain; counting sort (stable) into cell order (cell_order).
  const std::size_t n_old = p.size();
  const CellSort cells = sort_into_cells(p, g, per, threads);
  const std::size_t n = cells.order.size();
  // 4. Half list: j > i within r_i + r_j + skin, from the 27 surrounding cells.
  list_pairs(PairSearch{p, cells, g, per, skin}, n, threads, found_, start, partner);
  // 5. Reverse CSR (pairs where the grain is j), in ascending pair order.
  list_reverse(partner, n, rstart, rpair);
  // 6. Restore the history of surviving contacts, then the pair pass's scratch.
  carry_history(cells.order, n_old, threads);
  prepare_scratch(p, threads);
  // 7. Walls within reach of each grain; the positions the next rebuild test measures from.
  list_walls(p, walls, skin, threads, wfound_, wstart, wlist);
  x0 = p.x;
  y0 = p.y;
  z0 = p.z;
  // 8. Room for the next build's lists (step 2).
  spare_old_lists();
}

// The previous lists are kept between builds for their buffers' capacity: swapping them in,
// rather than fresh vectors, saves allocating and faulting in their pages at every build.
void NeighborList::take_old_lists() {
  prev_start_.swap(start);
  prev_partner_.swap(partner);
  prev_xi_.swap(xi);
  prev_m_roll_.swap(m_roll);
}

// Step 6: an old pair (a, b) with history is the new pair of the grains' new indices (a grain
// dropped at the sort has none: its contacts end). Each new list is sorted, so a binary search
// finds it; the spring is antisymmetric, so it flips sign when the grains traded the i side.
// Only the old pairs with history are looked up (the contacts, a fraction of the listed
// pairs), not every new pair; old pairs map to distinct new ones, so the threads write apart.
// The histories zeroed, restored and the contacts they mark (touching) in one parallel region.
void NeighborList::carry_history(const std::vector<std::uint32_t>& order, std::size_t n_old,
                                 int threads) {
  const std::vector<std::uint32_t>& old_start = prev_start_;
  const std::vector<std::uint32_t>& old_partner = prev_partner_;
  const std::vector<Vec3>& old_xi = prev_xi_;
  const std::vector<Vec3>& old_m_roll = prev_m_roll_;
  const std::size_t n = order.size();
  const std::size_t n_pairs = partner.size();
  fit(xi, n_pairs);
  fit(m_roll, n_pairs);
  fit(touching, n_pairs);
  const std::size_t n_listed_old = old_start.empty() ? 0 : old_start.size() - 1;
  const bool carry = !old_partner.empty();
  constexpr std::uint32_t kDropped = ~std::uint32_t{0};
  std::vector<std::uint32_t>& new_index = new_index_;  // kept for capacity, as the lists
  if (carry) {
    new_index.assign(n_old, kDropped);
    for (std::size_t k = 0; k < n; ++k) new_index[order[k]] = static_cast<std::uint32_t>(k);
  }
  const long long n_old_listed = carry ? static_cast<long long>(std::min(n_listed_old, n_old)) : 0;
  const long long n_pairs_ll = static_cast<long long>(n_pairs);
#pragma omp parallel num_threads(threads)
  {
#pragma omp for schedule(static)  // (its end is a barrier: the restore below writes into it)
    for (long long kk = 0; kk < n_pairs_ll; ++kk) {
      const auto k = static_cast<std::size_t>(kk);
      xi[k] = Vec3{};
      m_roll[k] = Vec3{};
    }
#pragma omp for schedule(static)
    for (long long aa = 0; aa < n_old_listed; ++aa) {
      const auto a = static_cast<std::size_t>(aa);
      const std::uint32_t na = new_index[a];
      if (na == kDropped) continue;
      for (std::uint32_t old_k = old_start[a]; old_k < old_start[a + 1]; ++old_k) {
        const ContactHistory h{old_xi[old_k], old_m_roll[old_k]};
        if (!nonzero(h)) continue;
        const std::uint32_t b = old_partner[old_k];
        const std::uint32_t nb = b < n_old ? new_index[b] : kDropped;
        if (nb == kDropped) continue;
        const std::uint32_t i = std::min(na, nb), j = std::max(na, nb);
        const auto first = partner.begin() + start[i];
        const auto last = partner.begin() + start[i + 1];
        const auto it = std::lower_bound(first, last, j);
        if (it == last || *it != j) continue;  // out of reach now
        const auto k = static_cast<std::size_t>(it - partner.begin());
        set_history(k, i == na ? h : ContactHistory{-h.xi, -h.m_roll});
      }
    }
#pragma omp for schedule(static)
    for (long long kk = 0; kk < n_pairs_ll; ++kk) {
      const auto k = static_cast<std::size_t>(kk);
      touching[k] = nonzero(history(k)) ? 1 : 0;
    }
  }
}

// Step 8: the buffers the next build swaps in (step 2) get room for lists of this size now,
// written once, while the grains are set up: else the first build of a run's stepping would
// allocate its lists afresh and fault their pages in. Later builds find the room.
void NeighborList::spare_old_lists() {
  spare(prev_start_, start.size());
  spare(prev_partner_, partner.size());
  spare(prev_xi_, xi.size());
  spare(prev_m_roll_, m_roll.size());
}

void NeighborList::prepare_scratch(const Particles& p, int threads) {
  ++generation;
  const std::size_t n = start.empty() ? 0 : start.size() - 1;
  const long long n_pairs = static_cast<long long>(partner.size());
  const long long n_grains = static_cast<long long>(n);
  fit(rpos, rpair.size());  // each entry written below (rpair is a permutation of the pairs)
  fit(m_eff, partner.size());
  fit(owner, partner.size());
  rmin.resize(n);
#pragma omp parallel num_threads(threads)
  {
#pragma omp for schedule(static) nowait
    for (long long kk = 0; kk < n_pairs; ++kk) {
      const auto k = static_cast<std::size_t>(kk);
      rpos[rpair[k]] = static_cast<std::uint32_t>(k);
    }
#pragma omp for schedule(static)
    for (long long ii = 0; ii < n_grains; ++ii) {
      const auto i = static_cast<std::size_t>(ii);
      for (std::uint32_t k = start[i]; k < start[i + 1]; ++k) {
        owner[k] = static_cast<std::uint32_t>(i);
        const std::uint32_t j = partner[k];
        const double m_i = p.m[i], m_j = p.m[j];
        m_eff[k] = p.inv_m[i] == 0.0 ? m_j : p.inv_m[j] == 0.0 ? m_i : m_i * m_j / (m_i + m_j);
      }
    }
    // (the loop above ends in a barrier: every owner is written) The reverse list is in
    // ascending pair order and the pairs in ascending i, so j's first reverse pair has the
    // smallest i.
#pragma omp for schedule(static)
    for (long long jj = 0; jj < n_grains; ++jj) {
      const auto j = static_cast<std::size_t>(jj);
      rmin[j] = rstart[j] < rstart[j + 1] ? owner[rpair[rstart[j]]] : static_cast<std::uint32_t>(j);
    }
  }
  rmin_tail.resize(n + 1);  // a suffix minimum (serial: one pass over rmin a build)
  rmin_tail[n] = static_cast<std::uint32_t>(n);
  for (std::size_t j = n; j-- > 0;) rmin_tail[j] = std::min(rmin_tail[j + 1], rmin[j]);
  // The pair pass writes a pair's slots in the same step as the gather reads them, for the
  // same contacts (System::compute_forces): they are sized, not cleared.
  fit(pair_f, partner.size());
  fit(pair_tj, partner.size());
}

}  // namespace dosekit::dem
