// Sweep execution: serial, over MPI ranks, and the fake runner for tests.
#include "dosekit/dem/sweep/run.hpp"

#include "dosekit/dem/case/run.hpp"  // code_version()

// The C API only: keep the deprecated MPI C++ bindings (and their library) out.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <csignal>
#include <cstdlib>
#include <limits>
#include <memory>
#include <stdexcept>

namespace dosekit::dem {

SweepCounts run_sweep(const std::vector<CaseSpec>& cases, SweepStore& store,
                      const CaseRunner& runner, const SweepProgress& progress) {
  SweepCounts counts;
  counts.total = static_cast<std::int64_t>(cases.size());
  std::int64_t done = 0;
  for (const auto& spec : cases) {
    // Checked just before running, so two concurrent sweeps on one store mostly share work.
    if (store.contains(spec.key())) {
      ++counts.skipped;
    } else {
      const CaseOutcome outcome = runner(spec);
      if (store.insert(spec, outcome, code_version())) {
        ++counts.run;
      } else {
        ++counts.skipped;  // a concurrent writer stored it first; its row stands
      }
    }
    ++done;
    if (progress) progress(done, counts.total);
  }
  return counts;
}

std::vector<FinishedCase> collect_finished(const std::vector<CaseSpec>& cases, SweepStore& store) {
  std::vector<FinishedCase> out;
  for (const auto& spec : cases) {
    if (auto o = store.find(spec.key())) out.push_back(FinishedCase{spec, std::move(*o)});
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// MPI

bool launched_by_mpi() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr || std::getenv("PMI_SIZE") != nullptr;
}

MpiSession::MpiSession() {
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (!initialised) {
    if (MPI_Init(nullptr, nullptr) != MPI_SUCCESS) throw std::runtime_error("MPI_Init failed");
    m_owns = true;
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &m_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &m_size);
}

MpiSession::~MpiSession() {
  if (m_owns) MPI_Finalize();
}

int MpiSession::broadcast(int value) const {
  MPI_Bcast(&value, 1, MPI_INT, 0, MPI_COMM_WORLD);
  return value;
}

namespace {

enum Tag : int { kReady = 1, kResult = 2, kError = 3, kWork = 4, kStop = 5 };

nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}
double number_of(const nlohmann::json& j) {
  return j.is_null() ? std::numeric_limits<double>::quiet_NaN() : j.get<double>();
}

std::string encode(std::int64_t index, const CaseOutcome& o) {
  nlohmann::json j;
  j["index"] = index;
  j["mass_rate_kg_s"] = number_or_null(o.mass_rate_kg_s);
  j["mass_rate_ci95_kg_s"] = number_or_null(o.mass_rate_ci95_kg_s);
  j["t_empty_s"] = o.t_empty_s ? number_or_null(*o.t_empty_s) : nlohmann::json(nullptr);
  j["jammed"] = o.jammed;
  j["particles"] = o.particles;
  j["wall_s"] = o.wall_s;
  j["inputs_json"] = o.inputs_json;
  j["result_json"] = o.result_json;
  return j.dump();
}

CaseOutcome decode(const std::string& text, std::int64_t& index) {
  const nlohmann::json j = nlohmann::json::parse(text);
  index = j.at("index").get<std::int64_t>();
  CaseOutcome o;
  o.mass_rate_kg_s = number_of(j.at("mass_rate_kg_s"));
  o.mass_rate_ci95_kg_s = number_of(j.at("mass_rate_ci95_kg_s"));
  if (!j.at("t_empty_s").is_null()) o.t_empty_s = j.at("t_empty_s").get<double>();
  o.jammed = j.at("jammed").get<bool>();
  o.particles = j.at("particles").get<std::int64_t>();
  o.wall_s = j.at("wall_s").get<double>();
  o.inputs_json = j.at("inputs_json").get<std::string>();
  o.result_json = j.at("result_json").get<std::string>();
  return o;
}

void send_text(const std::string& text, int dest, int tag) {
  MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD);
}

/// Receives the next message from anyone: (source, tag, text).
std::string recv_text(int& source, int& tag) {
  MPI_Status st;
  MPI_Probe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &st);
  int count = 0;
  MPI_Get_count(&st, MPI_CHAR, &count);
  std::string text(static_cast<std::size_t>(count), '\0');
  MPI_Recv(text.data(), count, MPI_CHAR, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD,
           MPI_STATUS_IGNORE);
  source = st.MPI_SOURCE;
  tag = st.MPI_TAG;
  return text;
}

void worker_loop(const std::vector<CaseSpec>& cases, const CaseRunner& runner) {
  send_text("", 0, kReady);
  for (;;) {
    std::int64_t index = -1;
    MPI_Status st;
    MPI_Recv(&index, 1, MPI_INT64_T, 0, MPI_ANY_TAG, MPI_COMM_WORLD, &st);
    if (st.MPI_TAG == kStop) return;
    try {
      const CaseOutcome o = runner(cases.at(static_cast<std::size_t>(index)));
      send_text(encode(index, o), 0, kResult);
    } catch (const std::exception& e) {
      send_text(cases.at(static_cast<std::size_t>(index)).key() + ": " + e.what(), 0, kError);
    }
  }
}

SweepCounts dispatcher_loop(const MpiSession& mpi, const std::vector<CaseSpec>& cases,
                            SweepStore& store, const SweepProgress& progress) {
  SweepCounts counts;
  counts.total = static_cast<std::int64_t>(cases.size());
  std::vector<std::int64_t> pending;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    if (store.contains(cases[i].key())) {
      ++counts.skipped;
    } else {
      pending.push_back(static_cast<std::int64_t>(i));
    }
  }
  std::int64_t done = counts.skipped;
  if (progress && done > 0) progress(done, counts.total);
  std::size_t next = 0;
  int active = mpi.size() - 1;
  std::string error;
  while (active > 0) {
    int source = 0, tag = 0;
    const std::string text = recv_text(source, tag);
    if (tag == kResult) {
      std::int64_t index = -1;
      const CaseOutcome o = decode(text, index);
      const CaseSpec& spec = cases.at(static_cast<std::size_t>(index));
      if (store.insert(spec, o, code_version())) {
        ++counts.run;
      } else {
        ++counts.skipped;
      }
      ++done;
      if (progress) progress(done, counts.total);
    } else if (tag == kError && error.empty()) {
      error = "rank " + std::to_string(source) + ": " + text;
    }
    if (error.empty() && next < pending.size()) {
      const std::int64_t index = pending[next++];
      MPI_Send(&index, 1, MPI_INT64_T, source, kWork, MPI_COMM_WORLD);
    } else {
      const std::int64_t none = -1;
      MPI_Send(&none, 1, MPI_INT64_T, source, kStop, MPI_COMM_WORLD);
      --active;
    }
  }
  if (!error.empty()) throw std::runtime_error(error);
  return counts;
}

}  // namespace

SweepCounts run_sweep_mpi(const MpiSession& mpi, const std::vector<CaseSpec>& cases,
                          SweepStore* store, const CaseRunner& runner,
                          const SweepProgress& progress) {
  if (mpi.size() == 1) {
    if (store == nullptr) throw std::invalid_argument("run_sweep_mpi: rank 0 needs the store");
    return run_sweep(cases, *store, runner, progress);
  }
  if (mpi.rank() != 0) {
    worker_loop(cases, runner);
    return SweepCounts{static_cast<std::int64_t>(cases.size()), 0, 0};
  }
  if (store == nullptr) throw std::invalid_argument("run_sweep_mpi: rank 0 needs the store");
  return dispatcher_loop(mpi, cases, *store, progress);
}

// ---------------------------------------------------------------------------------------------
// Fake runner (test hook)

namespace {

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// Uniform in (0, 1).
double uniform(std::uint64_t& state) {
  return (static_cast<double>(splitmix64(state) >> 11) + 0.5) * 0x1.0p-53;
}

}  // namespace

CaseRunner make_fake_runner(const FakeRunnerParams& params) {
  const double factor = params.geometry.factor();
  auto calls = std::make_shared<std::int64_t>(0);
  return [params, factor, calls](const CaseSpec& spec) {
    if (params.kill_at >= 0 && (*calls)++ == params.kill_at) {
      std::raise(SIGKILL);  // the test's "killed mid-sweep": this case is never stored
    }
    std::uint64_t state = fnv1a(spec.key());
    const double u1 = uniform(state), u2 = uniform(state), u3 = uniform(state);
    const double z = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
    CaseOutcome o;
    o.jammed = params.jam_g_m_s2 > 0.0 && u3 < std::exp(-spec.g_m_s2 / params.jam_g_m_s2);
    const double w = params.c * factor * std::sqrt(spec.g_m_s2) * (1.0 + params.noise_rel * z);
    o.mass_rate_kg_s = o.jammed ? 0.0 : w;
    o.mass_rate_ci95_kg_s = 0.0;
    if (!o.jammed) o.t_empty_s = params.fill_mass_kg / w;
    o.particles = 1000;
    o.wall_s = 0.0;
    nlohmann::json in;
    in["runner"] = "fake";
    in["scenario"] = spec.scenario;
    in["g_m_s2"] = spec.g_m_s2;
    in["seed"] = spec.seed;
    in["c"] = params.c;
    in["noise_rel"] = params.noise_rel;
    o.inputs_json = in.dump();
    nlohmann::json res;
    res["mass_rate_kg_s"] = o.mass_rate_kg_s;
    res["jammed"] = o.jammed;
    o.result_json = res.dump();
    return o;
  };
}

}  // namespace dosekit::dem
