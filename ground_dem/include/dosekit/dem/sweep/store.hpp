// The crash-safe SQLite store of a sweep: one row per finished case, each written in its own
// transaction, UNIQUE on the case key, WAL journal + busy timeout for concurrent writers.
// A file that is not a dosekit sweep store (corrupted, foreign application_id or schema) is
// refused with StoreRefused and never written to.
// Context: host only. One SweepStore per thread; several processes may share one file.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include "dosekit/dem/sweep/campaign.hpp"

struct sqlite3;

namespace dosekit::dem {

/// The file exists but is not a store we may use. what() says why, naming the file.
class StoreRefused : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// SQLite application_id of a dosekit sweep store ("DKSW").
inline constexpr std::int32_t kStoreApplicationId = 0x444B5357;
/// Schema version (PRAGMA user_version) this code reads and writes.
inline constexpr std::int32_t kStoreSchemaVersion = 1;

class SweepStore {
 public:
  /// Opens `path`, creating a new store when the file does not exist or is empty.
  /// Throws StoreRefused for a file that is not a dosekit store (it is left untouched) and
  /// std::runtime_error for I/O errors.
  explicit SweepStore(const std::string& path);
  ~SweepStore();
  SweepStore(const SweepStore&) = delete;
  SweepStore& operator=(const SweepStore&) = delete;

  /// True when the case with this key is stored.
  [[nodiscard]] bool contains(const std::string& key);
  /// Stores a finished case in one transaction with its inputs, the code version and the
  /// result. Returns false (and changes nothing) when the case was already stored.
  bool insert(const CaseSpec& spec, const CaseOutcome& outcome, const std::string& version);
  /// The stored outcome of a case, if any.
  [[nodiscard]] std::optional<CaseOutcome> find(const std::string& key);
  /// Number of stored cases (of every sweep that shares the file).
  [[nodiscard]] std::int64_t size();
  /// Result of PRAGMA integrity_check ("ok" when sound).
  [[nodiscard]] std::string integrity_check();

  [[nodiscard]] const std::string& path() const { return m_path; }

 private:
  void exec(const char* sql);
  void validate_or_create();
  sqlite3* m_db = nullptr;
  std::string m_path;
};

}  // namespace dosekit::dem
