// The one CSV form of a gravity profile, and its reader, which allocates nothing: the flight
// side reads a profile into a GravityProfile<T, N>, the ground side (ground_dem, hil_sim, the
// CLI) into containers of its own through the same function.
//
//   t_s,g_m_s2[,gx_m_s2,gy_m_s2]
//
// t_s: time (s); g_m_s2: gravity along the hopper axis, positive towards the outlet (m/s^2);
// gx_m_s2, gy_m_s2: lateral components (m/s^2), 0 when absent. In the ground engine's frame
// (z up the hopper axis) the vector is (gx, gy, -g). Also read, for files written before the
// names carried units: `t_s,g` and `t_s,g_m_s2,gx,gy` (the same columns), and the vector form
// `t_s,gx,gy,gz` (z up the axis, so g_m_s2 = -gz).
//
// Rules: a header line first; blank lines and lines starting with '#' are skipped anywhere;
// a CR before the LF and spaces or tabs around a cell are ignored; every data row has the
// header's column count; every cell is a finite decimal number (std::from_chars, so the value
// is the correctly rounded double of the text); t_s increases strictly.
// Context: pure function of the text and the sink, any thread, reentrant; no heap, no
// exceptions (provided the sink throws none).
#pragma once

#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <span>
#include <string_view>
#include <system_error>
#include <utility>

#include "dosekit/flight/gravity_profile.hpp"
#include "dosekit/flight/scalar.hpp"
#include "dosekit/flight/status.hpp"

namespace dosekit::flight {

/// One point of a gravity profile (SI units, the axis convention of the file comment): a row
/// of the CSV form, and the point type of the ground side's profiles.
struct GravityPoint {
  double t_s = 0.0;      ///< (s)
  double g_m_s2 = 0.0;   ///< along the hopper axis, positive towards the outlet (m/s^2)
  double gx_m_s2 = 0.0;  ///< lateral (m/s^2)
  double gy_m_s2 = 0.0;  ///< lateral (m/s^2)
};

/// The header forms read (see the file comment).
enum class ProfileCsvLayout : std::uint8_t {
  axis,          ///< t_s,g_m_s2 (or t_s,g)
  axis_lateral,  ///< t_s,g_m_s2,gx_m_s2,gy_m_s2 (or t_s,g_m_s2,gx,gy)
  vector_z_up,   ///< t_s,gx,gy,gz
};

/// What stopped the reader; none when the whole text was read.
enum class ProfileCsvFault : std::uint8_t {
  none,
  no_header,            ///< the text holds no line but blanks and comments
  bad_header,           ///< the first line is none of the header forms
  column_count,         ///< a data row with another number of cells than the header
  not_a_number,         ///< a cell that is not a decimal number
  not_finite,           ///< nan, inf, or a number beyond the double range
  time_not_increasing,  ///< t_s not above the previous row's
  sink_refused,         ///< the sink returned a status other than ok (sink_status)
};

struct ProfileCsvResult {
  ProfileCsvFault fault = ProfileCsvFault::none;
  std::size_t line = 0;    ///< 1-based line of the fault; 0 without one
  std::size_t column = 0;  ///< 0-based cell of a not_a_number / not_finite fault
  std::size_t cells = 0;   ///< cells found on the faulty line (column_count)
  std::size_t rows = 0;    ///< data rows the sink accepted
  ProfileCsvLayout layout = ProfileCsvLayout::axis;
  /// Views into the text read: valid only while that text lives (read a named string, not a
  /// temporary, when the result is to be formatted).
  std::string_view header;  ///< the header line, for messages
  std::string_view cell;    ///< the faulty cell
  Status sink_status = Status::ok;
  [[nodiscard]] bool ok() const noexcept { return fault == ProfileCsvFault::none; }
};

namespace detail {

[[nodiscard]] constexpr std::string_view trim_cell(std::string_view s) noexcept {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) {
    s.remove_prefix(1);
  }
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return s;
}

/// Splits `line` at commas into at most `max` trimmed cells; returns the number of cells
/// (which may exceed `max`: only the first `max` are stored).
[[nodiscard]] constexpr std::size_t split_cells(std::string_view line, std::string_view* cells,
                                                std::size_t max) noexcept {
  std::size_t n = 0;
  while (true) {
    const std::size_t comma = line.find(',');
    const std::string_view cell = line.substr(0, comma);
    if (n < max) cells[n] = trim_cell(cell);
    ++n;
    if (comma == std::string_view::npos) return n;
    line.remove_prefix(comma + 1);
  }
}

[[nodiscard]] constexpr bool header_is(const std::string_view* cells, std::size_t n,
                                       std::initializer_list<std::string_view> names) noexcept {
  if (n != names.size()) return false;
  std::size_t i = 0;
  for (const std::string_view name : names) {
    if (cells[i++] != name) return false;
  }
  return true;
}

}  // namespace detail

/// Reads `text` row by row, handing each point to `sink` (callable as Status(const
/// GravityPoint&)), and stops at the first fault. The work is linear in the text's length.
template <class Sink>
[[nodiscard]] ProfileCsvResult read_profile_csv(std::string_view text, Sink&& sink) noexcept(
    noexcept(sink(std::declval<const GravityPoint&>()))) {
  constexpr std::size_t kMaxCells = 4;
  ProfileCsvResult r;
  bool header_seen = false;
  std::size_t columns = 0;
  double t_prev = 0.0;
  std::size_t line_no = 0;
  while (!text.empty()) {
    const std::size_t eol = text.find('\n');
    const std::string_view raw = text.substr(0, eol);
    text.remove_prefix(eol == std::string_view::npos ? text.size() : eol + 1);
    ++line_no;
    const std::string_view line = detail::trim_cell(raw);
    if (line.empty() || line.front() == '#') continue;
    std::string_view cells[kMaxCells];
    const std::size_t n = detail::split_cells(line, cells, kMaxCells);
    if (!header_seen) {
      r.header = line;
      if (detail::header_is(cells, n, {"t_s", "g_m_s2"}) ||
          detail::header_is(cells, n, {"t_s", "g"})) {
        r.layout = ProfileCsvLayout::axis;
      } else if (detail::header_is(cells, n, {"t_s", "g_m_s2", "gx_m_s2", "gy_m_s2"}) ||
                 detail::header_is(cells, n, {"t_s", "g_m_s2", "gx", "gy"})) {
        r.layout = ProfileCsvLayout::axis_lateral;
      } else if (detail::header_is(cells, n, {"t_s", "gx", "gy", "gz"})) {
        r.layout = ProfileCsvLayout::vector_z_up;
      } else {
        r.fault = ProfileCsvFault::bad_header;
        r.line = line_no;
        return r;
      }
      columns = n;
      header_seen = true;
      continue;
    }
    if (n != columns) {
      r.fault = ProfileCsvFault::column_count;
      r.line = line_no;
      r.cells = n;
      return r;
    }
    double v[kMaxCells] = {};
    for (std::size_t c = 0; c < n; ++c) {
      std::string_view s = cells[c];
      if (s.size() > 1 && s.front() == '+' && s[1] != '-') s.remove_prefix(1);
      const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v[c]);
      const bool whole = end == s.data() + s.size() && !s.empty();
      if ((ec != std::errc() && ec != std::errc::result_out_of_range) || !whole) {
        r.fault = ProfileCsvFault::not_a_number;
      } else if (ec == std::errc::result_out_of_range || !std::isfinite(v[c])) {
        r.fault = ProfileCsvFault::not_finite;
      }
      if (r.fault != ProfileCsvFault::none) {
        r.line = line_no;
        r.column = c;
        r.cell = cells[c];
        return r;
      }
    }
    GravityPoint p;
    p.t_s = v[0];
    switch (r.layout) {
      case ProfileCsvLayout::axis:
        p.g_m_s2 = v[1];
        break;
      case ProfileCsvLayout::axis_lateral:
        p.g_m_s2 = v[1];
        p.gx_m_s2 = v[2];
        p.gy_m_s2 = v[3];
        break;
      case ProfileCsvLayout::vector_z_up:
        p.gx_m_s2 = v[1];
        p.gy_m_s2 = v[2];
        p.g_m_s2 = -v[3];
        break;
    }
    if (r.rows > 0 && !(p.t_s > t_prev)) {
      r.fault = ProfileCsvFault::time_not_increasing;
      r.line = line_no;
      r.cell = cells[0];
      return r;
    }
    const Status s = sink(static_cast<const GravityPoint&>(p));
    if (s != Status::ok) {
      r.fault = ProfileCsvFault::sink_refused;
      r.sink_status = s;
      r.line = line_no;
      return r;
    }
    t_prev = p.t_s;
    ++r.rows;
  }
  if (!header_seen) r.fault = ProfileCsvFault::no_header;
  return r;
}

/// Reads `text` into `out` (cleared first): the axis component of each row. The lateral
/// components are not kept (the flight models use g along the axis). A row with g < 0 or
/// beyond the capacity N is refused (sink_refused with invalid_parameter / capacity_exceeded).
template <Scalar T, std::size_t N>
[[nodiscard]] ProfileCsvResult read_profile_csv(std::string_view text,
                                                GravityProfile<T, N>& out) noexcept {
  out.clear();
  return read_profile_csv(text, [&out](const GravityPoint& p) noexcept {
    return out.push_back(from_double<T>(p.t_s), from_double<T>(p.g_m_s2));
  });
}

/// A short English description of a fault, for messages ("t_s must increase strictly").
[[nodiscard]] constexpr const char* to_string(ProfileCsvFault f) noexcept {
  switch (f) {
    case ProfileCsvFault::none:
      return "ok";
    case ProfileCsvFault::no_header:
      return "empty profile (no header 't_s,g_m_s2')";
    case ProfileCsvFault::bad_header:
      return "expected the header 't_s,g_m_s2' or 't_s,g_m_s2,gx_m_s2,gy_m_s2'";
    case ProfileCsvFault::column_count:
      return "wrong number of columns";
    case ProfileCsvFault::not_a_number:
      return "expected a number";
    case ProfileCsvFault::not_finite:
      return "not a finite number";
    case ProfileCsvFault::time_not_increasing:
      return "t_s must increase strictly";
    case ProfileCsvFault::sink_refused:
      return "point refused";
  }
  return "unknown fault";
}

/// The canonical name of cell `column` of `layout` (t_s, g_m_s2, gx_m_s2, gy_m_s2 or gz).
[[nodiscard]] constexpr const char* column_name(ProfileCsvLayout layout,
                                                std::size_t column) noexcept {
  if (column == 0) return "t_s";
  if (layout == ProfileCsvLayout::vector_z_up) {
    return column == 1 ? "gx" : column == 2 ? "gy" : "gz";
  }
  return column == 1 ? "g_m_s2" : column == 2 ? "gx_m_s2" : "gy_m_s2";
}

/// Writes "ORIGIN:LINE: what is wrong" for a fault into `out` (truncated to fit, always
/// NUL-terminated when `out` is not empty) and returns the message's length without the NUL:
/// the text every reader of the format shows, naming the line, the column and the cell.
[[nodiscard]] inline std::size_t format_profile_csv_fault(const ProfileCsvResult& r,
                                                          std::string_view origin,
                                                          std::span<char> out) noexcept {
  std::size_t n = 0;
  auto put = [&](std::string_view piece) {
    for (const char ch : piece) {
      if (n + 1 < out.size()) out[n] = ch;
      ++n;
    }
  };
  auto put_count = [&](std::size_t v) {
    char digits[24];
    const auto res = std::to_chars(digits, digits + sizeof digits, v);
    put(std::string_view(digits, static_cast<std::size_t>(res.ptr - digits)));
  };
  put(origin);
  if (r.line > 0) {
    put(":");
    put_count(r.line);
  }
  put(": ");
  switch (r.fault) {
    case ProfileCsvFault::bad_header:
      put(to_string(r.fault));
      put(", got '");
      put(r.header);
      put("'");
      break;
    case ProfileCsvFault::column_count:
      put("expected ");
      put_count(r.layout == ProfileCsvLayout::axis ? 2 : 4);
      put(" columns, got ");
      put_count(r.cells);
      break;
    case ProfileCsvFault::not_a_number:
    case ProfileCsvFault::not_finite:
      put("column ");
      put(column_name(r.layout, r.column));
      put(": ");
      put(to_string(r.fault));
      put(", got '");
      put(r.cell);
      put("'");
      break;
    case ProfileCsvFault::time_not_increasing:
      put(to_string(r.fault));
      put(", got ");
      put(r.cell);
      break;
    case ProfileCsvFault::sink_refused:
      put(to_string(r.fault));
      put(" (");
      put(to_string(r.sink_status));
      put(")");
      break;
    default:
      put(to_string(r.fault));
      break;
  }
  if (!out.empty()) out[n + 1 < out.size() ? n : out.size() - 1] = '\0';
  return n;
}

}  // namespace dosekit::flight
