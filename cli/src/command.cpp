#include "dosekit/cli/command.hpp"

#include <unistd.h>

#include <cstdio>
#include <iostream>

namespace dosekit::cli {

namespace {
std::vector<Command>& registry() {
  static std::vector<Command> r;  // function-local: safe against static-init order
  return r;
}
bool g_progress_open = false;
}  // namespace

bool register_command(Command cmd) {
  registry().push_back(std::move(cmd));
  return true;
}

const std::vector<Command>& commands() { return registry(); }

static void emit_human(const Json& value, const std::string& prefix) {
  if (value.is_object()) {
    for (const auto& [k, v] : value.as_object()) {
      std::string key = prefix.empty() ? k : prefix + "." + k;
      if (v.is_object() || (v.is_array() && !v.as_array().empty() && v.as_array()[0].is_object())) {
        emit_human(v, key);
      } else {
        std::printf("%-28s %s\n", key.c_str(), v.dump().c_str());
      }
    }
  } else if (value.is_array()) {
    const auto& a = value.as_array();
    for (std::size_t i = 0; i < a.size(); ++i) {
      emit_human(a[i], prefix + "[" + std::to_string(i) + "]");
    }
  } else {
    std::printf("%-28s %s\n", prefix.c_str(), value.dump().c_str());
  }
}

void emit(const Json& result, bool json) {
  if (json) {
    std::string text = result.dump();
    std::fwrite(text.data(), 1, text.size(), stdout);
    std::fputc('\n', stdout);
  } else {
    emit_human(result, "");
  }
  std::fflush(stdout);
}

bool stderr_is_terminal() { return ::isatty(2) == 1; }

void progress(const std::string& line) {
  if (!stderr_is_terminal()) return;
  std::fprintf(stderr, "\r\033[K%s", line.c_str());
  std::fflush(stderr);
  g_progress_open = true;
}

void progress_done() {
  if (g_progress_open) {
    std::fputc('\n', stderr);
    g_progress_open = false;
  }
}

}  // namespace dosekit::cli
