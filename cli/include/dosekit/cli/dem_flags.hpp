// The run flags of `dosekit dem run` and `dosekit dem sweep`: flag -> CaseConfig field and what
// --help says of it, one table for both commands. The values go to dem::set_field as written:
// ground_dem parses and validates them (dem::validate), so the ranges live in one place.
#pragma once

#include <string>
#include <vector>

namespace dosekit::cli {

struct DemRunFlag {
  const char* flag;   ///< without the leading "--"
  const char* field;  ///< the CaseConfig field (config_fields.hpp)
  const char* help;
};

/// Every run flag, in --help order.
[[nodiscard]] const std::vector<DemRunFlag>& dem_run_flags();

/// --help's type of a field's value: TEXT, INT or NUM (ground_dem parses it).
[[nodiscard]] const char* dem_value_type(const std::string& field);

}  // namespace dosekit::cli
