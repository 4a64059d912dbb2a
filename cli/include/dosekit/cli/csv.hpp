// Reading CSV input files for CLI commands (sensor logs, ground tables): a header row of column
// names, then data rows. Every error is a UsageError naming the file and the 1-based line, so a
// bad file gives exit 2 with "LOG.csv:7: column 'mass_kg': expected a number, got 'x'".
// Format: comma-separated, fields trimmed of spaces/tabs, CRLF accepted, blank lines and lines
// starting with '#' skipped (provenance comments). No quoted fields (the files are numeric).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace dosekit::cli {

class CsvTable {
 public:
  /// Reads and parses `path`. Throws UsageError when the file cannot be read, has no header,
  /// repeats a column name, or a row has a different number of fields than the header.
  static CsvTable read(const std::string& path);
  /// Parses `text`; `name` is used in error messages (usually the path).
  static CsvTable parse(const std::string& text, const std::string& name);

  [[nodiscard]] const std::string& name() const { return m_name; }
  [[nodiscard]] const std::vector<std::string>& columns() const { return m_columns; }
  [[nodiscard]] std::size_t rows() const { return m_rows.size(); }
  /// The raw bytes that were parsed (for checksums of the source).
  [[nodiscard]] const std::string& text() const { return m_text; }

  [[nodiscard]] std::optional<std::size_t> find(const std::string& column) const;
  /// Index of a column that must exist; UsageError "NAME: missing column 'x' (has: a, b)".
  [[nodiscard]] std::size_t require(const std::string& column) const;

  [[nodiscard]] const std::string& field(std::size_t row, std::size_t col) const;
  /// Finite number; UsageError "NAME:LINE: column 'c': expected a number, got '...'".
  [[nodiscard]] double number(std::size_t row, std::size_t col) const;
  /// 0 or 1 (also "true"/"false"); UsageError naming the line otherwise.
  [[nodiscard]] bool boolean(std::size_t row, std::size_t col) const;
  /// All values of a numeric column, checked as number().
  [[nodiscard]] std::vector<double> numbers(std::size_t col) const;
  /// 1-based line of a data row in the source.
  [[nodiscard]] std::size_t line(std::size_t row) const { return m_lines.at(row); }
  /// "NAME:LINE" of a row, for messages.
  [[nodiscard]] std::string where(std::size_t row) const;

 private:
  std::string m_name, m_text;
  std::vector<std::string> m_columns;
  std::vector<std::vector<std::string>> m_rows;
  std::vector<std::size_t> m_lines;
};

/// FNV-1a 64-bit hash of bytes (checksums of source files in generated code).
[[nodiscard]] std::uint64_t fnv1a64(const std::string& bytes);

}  // namespace dosekit::cli
