// The DEM system: grains, walls, gravity and the contact laws, advanced by velocity Verlet
// (translation and rotation). The driver loop is written once here; scenarios set it up.
#pragma once

#include <atomic>
#include <cstdint>
#include <iosfwd>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "dosekit/dem/engine/contact/contact_model.hpp"
#include "dosekit/dem/engine/gravity.hpp"
#include "dosekit/dem/engine/neighbor_list.hpp"
#include "dosekit/dem/engine/particles.hpp"
#include "dosekit/dem/engine/walls.hpp"

namespace dosekit::dem {

struct ContactBatch;

struct SystemParams {
  ContactModel pair;  ///< grain-grain law
  ContactModel wall;  ///< grain-wall law (same law, wall friction)
  double dt_s = 1e-6;
  double skin_m = 2.5e-4;
  Periodic periodic;
  Bounds bounds{{-1, -1, -1}, {1, 1, 1}};
  int threads = 1;
  /// When set, each step lists the active grains that have left (System::exits): below
  /// exit_z_m (through the outlet), above the top of `bounds`, or out past a side of it that is
  /// not periodic; and deactivates them.
  bool watch_exits = false;
  double exit_z_m = 0.0;
  /// Whether, on more than one thread, a step whose lists hold runs the integration in the
  /// force pass (System::step). Off: a pass of its own every step. The same results either way
  /// (a test holds them equal); the switch is kept to show that.
  bool fused_steps = true;
};

class System {
 public:
  Particles p;
  std::vector<Wall> walls;
  GravityProfile gravity;
  SystemParams prm;
  NeighborList nl;
  double t_s = 0.0;
  std::uint64_t steps = 0;
  std::uint64_t rebuilds = 0;
  std::uint64_t steps_fused = 0;   ///< steps whose integration ran in the force pass
  double worst_overlap_rel = 0.0;  ///< max over the run of overlap / (smaller diameter)
  /// The gravity profile's clock starts here (gate opening); before it, g = profile(0).
  double gravity_t0_s = std::numeric_limits<double>::infinity();

  /// Builds the lists and the initial forces; call after filling p and walls.
  void setup();
  /// One velocity-Verlet step of dt. On more than one thread each step's force pass also works
  /// out where the next step will move every grain, and so whether that step needs new lists;
  /// a step that does not runs its integration in its force pass (prm.fused_steps). So between
  /// two steps the grains are the System's: change them (or the lists) only before setup(), or
  /// call rebuild() after; the step deactivates the grains that left (System::exits) itself.
  void step();
  /// Forces a rebuild (after grains were removed or a wall switched).
  void rebuild();
  /// Translational + rotational kinetic energy of the active grains (J), summed in index order.
  [[nodiscard]] double kinetic_energy() const;
  /// The grains that left the domain in the last step (prm.watch_exits), in index order,
  /// deactivated by it (their forces in that step applied). Found by the force pass, each
  /// thread over its own grains: a serial test of every grain's position after each step would
  /// draw every line the other threads wrote over to the calling core.
  [[nodiscard]] const std::vector<std::uint32_t>& exits() const { return exits_; }

 private:
  void predict_velocities(double half_dt);
  /// Forces and torques at the current positions; kick_h != 0 also applies the second half
  /// kick v += kick_h F/m (and the rotational one) to each grain once its forces are final,
  /// and on more than one thread works out the next step's largest displacement since the
  /// build (ahead_).
  /// `integrate`: first the step's first half kick and drift (of kick_h), each thread on its
  /// block of the pass, and the predicted velocities.
  /// The driver of the steps below (system.cpp describes the passes).
  void compute_forces(double kick_h, bool integrate);
  struct ForcePass;  ///< a pass's constants, shared by its threads (system.cpp)
  struct Block;      ///< a thread's block of grains in a pass (system.cpp)
  /// The calling thread's block in a parallel region: pass_edges_'s, or an equal part.
  [[nodiscard]] Block own_block() const;
  /// Before the parallel region: the blocks, the scratch sized, the pass's constants.
  ForcePass plan_force_pass(double kick_h, bool integrate);
  /// Pass 1, per thread: its block's pairs, in batches (test_pairs, fill_contacts,
  /// flush_batch); the largest relative overlap into `worst`, the time spent waiting into
  /// `waited` (s).
  void pair_pass(const ForcePass& pass, const Block& block, std::size_t me, double& worst,
                 double& waited);
  /// Waits for the drift of the blocks after `me`; returns the time waited (s).
  double wait_for_later_drifts(const ForcePass& pass, std::size_t me) const;
  std::size_t test_pairs(const ForcePass& pass, std::uint32_t k, std::uint32_t k_end, std::size_t e,
                         ContactBatch& batch);
  void fill_contacts(std::size_t first, std::size_t end, ContactBatch& batch) const;
  std::uint64_t flush_batch(const ForcePass& pass, const Block& block, ContactBatch& batch,
                            double& worst);
  /// Pass 2, per thread: each grain of its block gathers its forces (gather_grains), then the
  /// kick; the largest relative overlap into `worst`, displacement into `ahead`.
  void gather_pass(const ForcePass& pass, const Block& block, std::size_t me, double& worst,
                   double& ahead, double& waited);
  void gather_grains(const ForcePass& pass, const Block& block, bool direct,
                     std::vector<std::uint32_t>& imports, std::vector<std::uint32_t>& my_exits,
                     double& worst_out, double& ahead_out);
  /// After the parallel region: the next pass's blocks, worst_overlap_rel, ahead_, exits_.
  void close_force_pass(const ForcePass& pass, std::size_t team_used, double worst, double ahead);
  /// The work of grain i in the pair pass, which splits it into the threads' blocks (the split
  /// changes which thread computes a grain, never a result): its listed pairs and its
  /// contacts in the last pass.
  [[nodiscard]] std::uint64_t weight(std::size_t i) const;
  /// For new lists (or thread count): equal blocks, their work by the lists alone.
  void weigh_blocks();
  /// The pass's blocks (pass_edges_) at the threads' shares of the work (share_cum_), each
  /// edge walked from the last pass's; the blocks' work (pass_work_).
  void place_edges();
  /// The threads' shares of that work (fractions summing to 1; equal at first): share_work
  /// turns them into the blocks' edges (share_cum_) for the next pass, learn_speeds moves
  /// them towards each thread's measured speed in the last one (pass_busy_), so that a
  /// slower vCPU, or a block the weights misjudge, gets less. Which thread computes a grain
  /// never changes a result, so neither does this.
  void share_work();
  void learn_speeds();
  std::vector<double> work_share_, share_cum_, pass_busy_, speed_scratch_;
  /// Per thread: its block's work in the last pair pass by that pass's contacts (block_work_,
  /// summed in the pass), and by the weights the block was placed with (pass_work_).
  std::vector<std::uint64_t> block_work_;
  std::vector<double> pass_work_;
  std::vector<std::size_t> edge_scratch_;
  /// Per thread: the last force pass (force_epoch_) whose pairs it has finished, its slots
  /// written; the gather of a later thread's block waits for it before reading them. Padded to
  /// a cache line each. A copy of a System starts with its own flags, at 0.
  class PassFlags {
   public:
    PassFlags() = default;
    PassFlags(const PassFlags& /*other*/) {}
    PassFlags& operator=(const PassFlags& other) {
      if (this != &other) flag_.reset(), size_ = 0;  // fresh, for this System's epochs
      return *this;
    }
    void size_for(std::size_t team) {
      if (team > size_) flag_ = std::make_unique<Flag[]>(team), size_ = team;
    }
    void publish(std::size_t t, std::uint64_t epoch) {
      flag_[t].epoch.store(epoch, std::memory_order_release);
    }
    void wait(std::size_t t, std::uint64_t epoch) const {
      for (int spins = 0; flag_[t].epoch.load(std::memory_order_acquire) < epoch; ++spins) {
        if (spins < 4096) {
          pause();
        } else {
          std::this_thread::yield();  // more threads than cores: let the writer run
        }
      }
    }

   private:
    struct alignas(64) Flag {
      std::atomic<std::uint64_t> epoch{0};
    };
    static void pause() {
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#elif defined(__aarch64__) || defined(__arm__)
      asm volatile("yield");
#endif
    }
    std::unique_ptr<Flag[]> flag_;
    std::size_t size_ = 0;
  };
  PassFlags pairs_done_;
  /// Per thread: the last force pass whose integration it has done on its block; a thread
  /// waits for those of the later blocks before its pairs reach their grains
  /// (NeighborList::rmin_tail).
  PassFlags drifted_;
  std::uint64_t force_epoch_ = 0;
  /// What the last force pass worked out for the next step: the largest squared displacement
  /// since the build that its drift will give (the same arithmetic as the drift, so the same
  /// bits as measuring it after), for the lists of `generation` and a step of `dt_s`. Not
  /// valid on one thread, after setup() (no kick) or after rebuild().
  struct Ahead {
    bool valid = false;
    double disp2 = 0.0;
    std::uint64_t generation = 0;
    double dt_s = 0.0;
  };
  Ahead ahead_;
  std::uint64_t weighed_generation_ = ~std::uint64_t{0};  ///< nl.generation the split is for
  /// Reactions on each grain (minus the forces on the i of its pairs, the torques on it as j)
  /// summed in pair order by the pair pass where one thread holds all of them (rmin); one
  /// record per grain, as a contact adds to all six of its j's at once.
  struct Reaction {
    double fx, fy, fz, tx, ty, tz;
  };
  std::vector<Reaction> reaction_;
  /// The forces and torques on each grain from the pairs where it is i, summed in pair order
  /// by the pair pass. The gather adds the two, and leaves both zero for the next pass: no
  /// clearing pass, and zeros whatever a re-sort permutes or drops. Scratch: not saved, a copy
  /// or a load starts from zeros.
  std::vector<Reaction> action_;
  /// The first grain of each thread's block in the last pair pass (size team + 1).
  std::vector<std::size_t> pass_edges_;
  std::vector<std::vector<std::uint32_t>> exits_of_;    ///< per thread, its grains' exits
  std::vector<std::vector<std::uint32_t>> imports_of_;  ///< per thread: grains with slots to read
  std::vector<std::uint32_t> exits_;
};

/// The grains and the neighbour list with its contact history, raw: the state part of a run's
/// checkpoint (a run continued from it is bit-identical), also used by bench_dem_chute to keep
/// a warmed state. Defined with the checkpoint code in run.cpp. Reading throws
/// std::runtime_error naming `what` on a truncated or corrupt stream.
void write_grains_state(std::ostream& out, const System& s);
void read_grains_state(std::istream& in, const std::string& what, System& s);

}  // namespace dosekit::dem
