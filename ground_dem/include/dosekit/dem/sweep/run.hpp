// Runs the cases of a sweep that the store does not hold yet, storing each as it finishes:
// in this process, or distributed over MPI ranks (rank 0 dispatches and is the only writer;
// every other rank runs one case at a time). Also the deterministic fake runner that the
// tests use in place of the DEM engine (a documented test hook, `--runner fake`).
// Context: host only; call from the main thread.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dosekit/dem/sweep/campaign.hpp"
#include "dosekit/dem/sweep/fit.hpp"
#include "dosekit/dem/sweep/store.hpp"

namespace dosekit::dem {

struct SweepCounts {
  std::int64_t total = 0;    ///< cases in the plan
  std::int64_t run = 0;      ///< run and stored by this invocation
  std::int64_t skipped = 0;  ///< already stored (by an earlier or a concurrent run)
};

/// Called on the dispatching process after each stored case: (finished so far, total).
using SweepProgress = std::function<void(std::int64_t done, std::int64_t total)>;

/// Runs the missing cases here, one after another, each stored in its own transaction.
SweepCounts run_sweep(const std::vector<CaseSpec>& cases, SweepStore& store,
                      const CaseRunner& runner, const SweepProgress& progress = {});

/// The stored outcomes of the planned cases, in plan order (missing ones are left out).
[[nodiscard]] std::vector<FinishedCase> collect_finished(const std::vector<CaseSpec>& cases,
                                                         SweepStore& store);

/// True when this process was started by an MPI launcher (OMPI_COMM_WORLD_SIZE or PMI_SIZE
/// is set); only then may MpiSession be created.
[[nodiscard]] bool launched_by_mpi();

/// MPI_Init on construction (unless already initialised), MPI_Finalize on destruction.
class MpiSession {
 public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  [[nodiscard]] int rank() const { return m_rank; }
  [[nodiscard]] int size() const { return m_size; }
  /// Rank 0's `value` on every rank (MPI_Bcast).
  [[nodiscard]] int broadcast(int value) const;

 private:
  int m_rank = 0;
  int m_size = 1;
  bool m_owns = false;
};

/// The distributed sweep: every rank calls it with the same plan. `store` is used on rank 0
/// only (others pass nullptr). With one rank it is run_sweep. A case that throws on a worker
/// stops the dispatch; rank 0 then throws std::runtime_error naming the rank and the case.
/// Counts are meaningful on rank 0.
SweepCounts run_sweep_mpi(const MpiSession& mpi, const std::vector<CaseSpec>& cases,
                          SweepStore* store, const CaseRunner& runner,
                          const SweepProgress& progress = {});

/// Parameters of the fake runner: Beverloo's law plus seeded noise, W = C·F·√g·(1 + σ·z).
struct FakeRunnerParams {
  BeverlooGeometry geometry{1856.0, 10.0e-3, 1.0e-3, 1.5, OrificeForm::circle, 0.0};
  double c = 0.58;             ///< C of the law (-)
  double noise_rel = 0.03;     ///< σ of the relative noise (-)
  double fill_mass_kg = 0.02;  ///< t_empty = fill mass / W (s)
  double jam_g_m_s2 = 0.0;     ///< jam probability exp(−g / jam_g); 0 = never jams
  std::int64_t kill_at = -1;   ///< test aid: raise(SIGKILL) in the N-th case it runs (0-based)
};

/// A deterministic runner: the same case always gives the same outcome (noise from a hash
/// of the case key). Stands in for run_case in tests of the sweep machinery.
[[nodiscard]] CaseRunner make_fake_runner(const FakeRunnerParams& params);

}  // namespace dosekit::dem
