// JSON output of the CLI: nlohmann's ordered_json, so that keys stay in insertion order,
// doubles print as the shortest text that reads back exactly, and NaN / inf print as null.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace dosekit::cli {

using Json = nlohmann::ordered_json;

/// A JSON value of an optional: null when empty.
template <class T>
Json opt_json(const std::optional<T>& v) {
  return v ? Json(*v) : Json();
}

/// JSON text of `value` (compact for indent < 0); bytes that are not UTF-8 are replaced.
std::string dump_json(const Json& value, int indent = -1);

}  // namespace dosekit::cli
