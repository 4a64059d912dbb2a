// The synopsis `dosekit <command> --help` prints (usage.cpp).
#pragma once

#include <string>

namespace dosekit::cli {

/// Synopsis and manual pointer of a registered command, or nullptr if it has none.
const char* command_usage(const std::string& name);

}  // namespace dosekit::cli
