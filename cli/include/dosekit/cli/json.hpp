// A small ordered JSON writer for CLI output: numbers with 17 significant digits (round-trip
// exact for double), non-finite numbers as null, keys in insertion order.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace dosekit::cli {

class Json {
 public:
  using Object = std::vector<std::pair<std::string, Json>>;
  using Array = std::vector<Json>;

  Json() : m_value(nullptr) {}  // null
  Json(std::nullptr_t) : m_value(nullptr) {}
  Json(bool b) : m_value(b) {}
  Json(double d) : m_value(d) {}
  Json(float f) : m_value(static_cast<double>(f)) {}
  Json(int i) : m_value(static_cast<std::int64_t>(i)) {}
  Json(long i) : m_value(static_cast<std::int64_t>(i)) {}
  Json(long long i) : m_value(static_cast<std::int64_t>(i)) {}
  Json(unsigned i) : m_value(static_cast<std::int64_t>(i)) {}
  Json(unsigned long i) : m_value(static_cast<std::int64_t>(i)) {}
  Json(unsigned long long i) : m_value(static_cast<std::int64_t>(i)) {}
  Json(const char* s) : m_value(std::string(s)) {}
  Json(std::string s) : m_value(std::move(s)) {}
  template <class T>
  Json(const std::optional<T>& o) : Json() {
    if (o) *this = Json(*o);
  }

  static Json object() { Json j; j.m_value = Object{}; return j; }
  static Json array() { Json j; j.m_value = Array{}; return j; }

  /// Object: appends (or replaces) a key, keeping first-insertion order.
  Json& set(const std::string& key, Json value);
  /// Array: appends an element.
  Json& push(Json value);

  [[nodiscard]] bool is_object() const { return std::holds_alternative<Object>(m_value); }
  [[nodiscard]] bool is_array() const { return std::holds_alternative<Array>(m_value); }
  [[nodiscard]] const Object& as_object() const { return std::get<Object>(m_value); }
  [[nodiscard]] const Array& as_array() const { return std::get<Array>(m_value); }

  /// Compact JSON text (indent < 0) or pretty-printed with `indent` spaces.
  [[nodiscard]] std::string dump(int indent = -1) const;

  /// Formats a double as JSON: 17 significant digits, null when not finite.
  static std::string number(double d);

 private:
  void dump_to(std::string& out, int indent, int depth) const;
  std::variant<std::nullptr_t, bool, std::int64_t, double, std::string, Array, Object> m_value;
};

std::string json_escape(const std::string& s);

}  // namespace dosekit::cli
