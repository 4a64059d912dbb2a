// CSV reading for CLI inputs (see csv.hpp).
#include "dosekit/cli/csv.hpp"

#include <fstream>
#include <set>
#include <sstream>

#include "dosekit/cli/options.hpp"

namespace dosekit::cli {
namespace {

std::string trim(const std::string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
  return s.substr(b, e - b);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    out.push_back(
        trim(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

}  // namespace

CsvTable CsvTable::read(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw UsageError(path + ": cannot open file");
  std::stringstream ss;
  ss << f.rdbuf();
  if (f.bad()) throw UsageError(path + ": read error");
  return parse(ss.str(), path);
}

CsvTable CsvTable::parse(const std::string& text, const std::string& name) {
  CsvTable t;
  t.m_name = name;
  t.m_text = text;
  std::size_t pos = 0, line_no = 0;
  bool have_header = false;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) nl = text.size();
    const std::string line = trim(text.substr(pos, nl - pos));
    pos = nl + 1;
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    auto fields = split(line);
    if (!have_header) {
      std::set<std::string> seen;
      for (const auto& c : fields) {
        if (c.empty())
          throw UsageError(name + ":" + std::to_string(line_no) + ": empty column name in header");
        if (!seen.insert(c).second) {
          throw UsageError(name + ":" + std::to_string(line_no) + ": column '" + c +
                           "' appears twice");
        }
      }
      t.m_columns = std::move(fields);
      have_header = true;
      continue;
    }
    if (fields.size() != t.m_columns.size()) {
      throw UsageError(name + ":" + std::to_string(line_no) + ": expected " +
                       std::to_string(t.m_columns.size()) + " fields, got " +
                       std::to_string(fields.size()));
    }
    t.m_rows.push_back(std::move(fields));
    t.m_lines.push_back(line_no);
  }
  if (!have_header) throw UsageError(name + ": empty file (no header row)");
  return t;
}

std::optional<std::size_t> CsvTable::find(const std::string& column) const {
  for (std::size_t i = 0; i < m_columns.size(); ++i) {
    if (m_columns[i] == column) return i;
  }
  return std::nullopt;
}

std::size_t CsvTable::require(const std::string& column) const {
  if (auto i = find(column)) return *i;
  std::string have;
  for (const auto& c : m_columns) have += (have.empty() ? "" : ", ") + c;
  throw UsageError(m_name + ": missing column '" + column + "' (has: " + have + ")");
}

const std::string& CsvTable::field(std::size_t row, std::size_t col) const {
  return m_rows.at(row).at(col);
}

std::string CsvTable::where(std::size_t row) const {
  return m_name + ":" + std::to_string(line(row));
}

double CsvTable::number(std::size_t row, std::size_t col) const {
  try {
    return parse_double(field(row, col), "column '" + m_columns.at(col) + "'");
  } catch (const UsageError& e) {
    throw UsageError(where(row) + ": " + e.what());
  }
}

bool CsvTable::boolean(std::size_t row, std::size_t col) const {
  const std::string& f = field(row, col);
  if (f == "1" || f == "true") return true;
  if (f == "0" || f == "false") return false;
  throw UsageError(where(row) + ": column '" + m_columns.at(col) + "': expected 0 or 1, got '" + f +
                   "'");
}

std::vector<double> CsvTable::numbers(std::size_t col) const {
  std::vector<double> v;
  v.reserve(rows());
  for (std::size_t r = 0; r < rows(); ++r) v.push_back(number(r, col));
  return v;
}

std::uint64_t fnv1a64(const std::string& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return h;
}

}  // namespace dosekit::cli
