// SQLite store of sweep cases. Validation happens before anything is written: the file is
// read (application_id, user_version, schema, quick_check) and refused unless it is ours.
#include "dosekit/dem/sweep/store.hpp"

#include "dosekit/dem/case/run.hpp"  // code_version()

#include <sqlite3.h>
#include <sys/stat.h>

#include <cmath>
#include <limits>
#include <set>
#include <utility>

namespace dosekit::dem {

namespace {

constexpr int kBusyTimeoutMs = 30000;

constexpr const char* kSchema =
    "CREATE TABLE meta(key TEXT PRIMARY KEY NOT NULL, value TEXT NOT NULL);"
    "CREATE TABLE cases("
    " case_key TEXT PRIMARY KEY NOT NULL,"
    " scenario TEXT NOT NULL,"
    " run_flags TEXT NOT NULL,"
    " g_m_s2 REAL NOT NULL,"
    " seed INTEGER NOT NULL,"
    " inputs_json TEXT NOT NULL,"
    " code_version TEXT NOT NULL,"
    " mass_rate_kg_s REAL,"
    " mass_rate_ci95_kg_s REAL,"
    " t_empty_s REAL,"
    " jammed INTEGER NOT NULL,"
    " particles INTEGER NOT NULL,"
    " wall_s REAL NOT NULL,"
    " result_json TEXT NOT NULL,"
    " finished_utc TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ','now')));";

const std::set<std::string>& expected_case_columns() {
  static const std::set<std::string> cols = {
      "case_key",     "scenario",       "run_flags",           "g_m_s2",    "seed",   "inputs_json",
      "code_version", "mass_rate_kg_s", "mass_rate_ci95_kg_s", "t_empty_s", "jammed", "particles",
      "wall_s",       "result_json",    "finished_utc"};
  return cols;
}

/// A prepared statement that finalizes itself.
class Stmt {
 public:
  Stmt(sqlite3* db, const char* sql, const std::string& path) : m_db(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &m_stmt, nullptr) != SQLITE_OK) {
      throw std::runtime_error(path + ": " + sqlite3_errmsg(db));
    }
  }
  ~Stmt() { sqlite3_finalize(m_stmt); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  /// SQLITE_ROW or SQLITE_DONE; anything else is returned for the caller to judge.
  int step() { return sqlite3_step(m_stmt); }
  sqlite3_stmt* get() { return m_stmt; }
  void bind_text(int i, const std::string& s) {
    sqlite3_bind_text(m_stmt, i, s.c_str(), static_cast<int>(s.size()), SQLITE_TRANSIENT);
  }
  void bind_real(int i, double v) {
    if (std::isfinite(v)) {
      sqlite3_bind_double(m_stmt, i, v);
    } else {
      sqlite3_bind_null(m_stmt, i);
    }
  }
  void bind_int(int i, std::int64_t v) { sqlite3_bind_int64(m_stmt, i, v); }
  double column_real(int i) {
    if (sqlite3_column_type(m_stmt, i) == SQLITE_NULL)
      return std::numeric_limits<double>::quiet_NaN();
    return sqlite3_column_double(m_stmt, i);
  }
  std::string column_text(int i) {
    const unsigned char* t = sqlite3_column_text(m_stmt, i);
    return t ? std::string(reinterpret_cast<const char*>(t)) : std::string();
  }

 private:
  sqlite3* m_db;
  sqlite3_stmt* m_stmt = nullptr;
};

bool file_missing_or_empty(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return true;
  return S_ISREG(st.st_mode) && st.st_size == 0;
}

}  // namespace

SweepStore::SweepStore(const std::string& path) : m_path(path) {
  const bool fresh = file_missing_or_empty(path);
  int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_FULLMUTEX | (fresh ? SQLITE_OPEN_CREATE : 0);
  if (sqlite3_open_v2(path.c_str(), &m_db, flags, nullptr) != SQLITE_OK) {
    std::string msg = m_db ? sqlite3_errmsg(m_db) : "out of memory";
    sqlite3_close(m_db);
    m_db = nullptr;
    throw std::runtime_error(path + ": cannot open sweep store: " + msg);
  }
  sqlite3_busy_timeout(m_db, kBusyTimeoutMs);
  try {
    validate_or_create();
    // Only now that the file is known to be ours: WAL so readers and writers in several
    // processes never block each other for long, and FULL sync so a committed case survives.
    exec("PRAGMA journal_mode=WAL");
    exec("PRAGMA synchronous=FULL");
  } catch (...) {
    sqlite3_close(m_db);
    m_db = nullptr;
    throw;
  }
}

SweepStore::~SweepStore() {
  sqlite3_close(m_db);
}

void SweepStore::exec(const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(m_db, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    std::string msg = err ? err : sqlite3_errmsg(m_db);
    sqlite3_free(err);
    throw std::runtime_error(m_path + ": " + msg);
  }
}

void SweepStore::validate_or_create() {
  const std::string refuse =
      m_path + ": refusing to use this file as a sweep store (left untouched): ";
  auto read_int = [&](const char* sql) -> std::int64_t {
    sqlite3_stmt* st = nullptr;
    int rc = sqlite3_prepare_v2(m_db, sql, -1, &st, nullptr);
    if (rc == SQLITE_OK) rc = sqlite3_step(st);
    if (rc != SQLITE_ROW) {
      std::string msg = sqlite3_errmsg(m_db);
      int code = sqlite3_errcode(m_db);
      sqlite3_finalize(st);
      if (code == SQLITE_NOTADB || code == SQLITE_CORRUPT) {
        throw StoreRefused(refuse + "not a valid SQLite database (" + msg + ")");
      }
      throw std::runtime_error(m_path + ": " + msg);
    }
    std::int64_t v = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
    return v;
  };

  std::int64_t app_id = read_int("PRAGMA application_id");
  if (app_id == 0) {
    // Either a brand-new file or someone else's database without an application_id.
    exec("BEGIN IMMEDIATE");
    try {
      app_id = read_int("PRAGMA application_id");
      std::int64_t objects = read_int("SELECT count(*) FROM sqlite_master");
      if (app_id == 0 && objects != 0) {
        throw StoreRefused(refuse +
                           "an SQLite database of another application (application_id 0, " +
                           std::to_string(objects) + " schema objects)");
      }
      if (app_id == 0) {
        exec(kSchema);
        exec(("PRAGMA application_id=" + std::to_string(kStoreApplicationId)).c_str());
        exec(("PRAGMA user_version=" + std::to_string(kStoreSchemaVersion)).c_str());
        Stmt meta(m_db, "INSERT INTO meta(key, value) VALUES('created_by', ?1)", m_path);
        meta.bind_text(1, std::string("dosekit ") + code_version());
        if (meta.step() != SQLITE_DONE)
          throw std::runtime_error(m_path + ": " + sqlite3_errmsg(m_db));
        app_id = kStoreApplicationId;
      }
      exec("COMMIT");
    } catch (...) {
      sqlite3_exec(m_db, "ROLLBACK", nullptr, nullptr, nullptr);
      throw;
    }
  }
  if (app_id != kStoreApplicationId) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "application_id 0x%08llx, expected 0x%08x",
                  static_cast<unsigned long long>(static_cast<std::uint32_t>(app_id)),
                  static_cast<unsigned>(kStoreApplicationId));
    throw StoreRefused(refuse + "an SQLite database of another application (" + buf + ")");
  }
  const std::int64_t version = read_int("PRAGMA user_version");
  if (version != kStoreSchemaVersion) {
    throw StoreRefused(refuse + "sweep store schema version " + std::to_string(version) +
                       ", this dosekit reads version " + std::to_string(kStoreSchemaVersion));
  }
  std::set<std::string> cols;
  {
    Stmt info(m_db, "SELECT name FROM pragma_table_info('cases')", m_path);
    int rc = 0;
    while ((rc = info.step()) == SQLITE_ROW) cols.insert(info.column_text(0));
    if (rc != SQLITE_DONE)
      throw StoreRefused(refuse + "schema unreadable (" + sqlite3_errmsg(m_db) + ")");
  }
  if (cols != expected_case_columns()) {
    throw StoreRefused(refuse + "table 'cases' does not have the sweep store schema");
  }
  Stmt check(m_db, "PRAGMA quick_check", m_path);
  int rc = check.step();
  std::string verdict = rc == SQLITE_ROW ? check.column_text(0) : std::string(sqlite3_errmsg(m_db));
  if (verdict != "ok") throw StoreRefused(refuse + "corrupted (quick_check: " + verdict + ")");
}

bool SweepStore::contains(const std::string& key) {
  Stmt st(m_db, "SELECT 1 FROM cases WHERE case_key = ?1", m_path);
  st.bind_text(1, key);
  int rc = st.step();
  if (rc != SQLITE_ROW && rc != SQLITE_DONE)
    throw std::runtime_error(m_path + ": " + sqlite3_errmsg(m_db));
  return rc == SQLITE_ROW;
}

bool SweepStore::insert(const CaseSpec& spec, const CaseOutcome& o, const std::string& version) {
  exec("BEGIN IMMEDIATE");
  try {
    Stmt st(m_db,
            "INSERT INTO cases(case_key, scenario, run_flags, g_m_s2, seed, inputs_json, "
            "code_version, mass_rate_kg_s, mass_rate_ci95_kg_s, t_empty_s, jammed, particles, "
            "wall_s, result_json) VALUES(?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13,?14) "
            "ON CONFLICT(case_key) DO NOTHING",
            m_path);
    st.bind_text(1, spec.key());
    st.bind_text(2, spec.scenario);
    st.bind_text(3, spec.flags_text());
    st.bind_real(4, spec.g_m_s2);
    st.bind_int(5, static_cast<std::int64_t>(spec.seed));
    st.bind_text(6, o.inputs_json);
    st.bind_text(7, version);
    st.bind_real(8, o.mass_rate_kg_s);
    st.bind_real(9, o.mass_rate_ci95_kg_s);
    st.bind_real(10, o.t_empty_s.value_or(std::numeric_limits<double>::quiet_NaN()));
    st.bind_int(11, o.jammed ? 1 : 0);
    st.bind_int(12, o.particles);
    st.bind_real(13, o.wall_s);
    st.bind_text(14, o.result_json);
    if (st.step() != SQLITE_DONE) throw std::runtime_error(m_path + ": " + sqlite3_errmsg(m_db));
    const bool inserted = sqlite3_changes(m_db) == 1;
    exec("COMMIT");
    return inserted;
  } catch (...) {
    sqlite3_exec(m_db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

std::optional<CaseOutcome> SweepStore::find(const std::string& key) {
  Stmt st(m_db,
          "SELECT mass_rate_kg_s, mass_rate_ci95_kg_s, t_empty_s, jammed, particles, wall_s, "
          "inputs_json, result_json FROM cases WHERE case_key = ?1",
          m_path);
  st.bind_text(1, key);
  int rc = st.step();
  if (rc == SQLITE_DONE) return std::nullopt;
  if (rc != SQLITE_ROW) throw std::runtime_error(m_path + ": " + sqlite3_errmsg(m_db));
  CaseOutcome o;
  o.mass_rate_kg_s = st.column_real(0);
  o.mass_rate_ci95_kg_s = st.column_real(1);
  const double te = st.column_real(2);
  if (std::isfinite(te)) o.t_empty_s = te;
  o.jammed = sqlite3_column_int64(st.get(), 3) != 0;
  o.particles = sqlite3_column_int64(st.get(), 4);
  o.wall_s = st.column_real(5);
  o.inputs_json = st.column_text(6);
  o.result_json = st.column_text(7);
  return o;
}

std::int64_t SweepStore::size() {
  Stmt st(m_db, "SELECT count(*) FROM cases", m_path);
  if (st.step() != SQLITE_ROW) throw std::runtime_error(m_path + ": " + sqlite3_errmsg(m_db));
  return sqlite3_column_int64(st.get(), 0);
}

std::string SweepStore::integrity_check() {
  Stmt st(m_db, "PRAGMA integrity_check", m_path);
  if (st.step() != SQLITE_ROW) return sqlite3_errmsg(m_db);
  return st.column_text(0);
}

}  // namespace dosekit::dem
