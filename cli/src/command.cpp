#include "dosekit/cli/command.hpp"

#include <unistd.h>

#include <cstdio>

namespace dosekit::cli {

namespace {
std::vector<Command>& registry() {
  static std::vector<Command> r;  // function-local: safe against static-init order
  return r;
}
bool g_progress_open = false;

std::vector<std::string> words_of(const std::string& name) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (start <= name.size()) {
    auto sp = name.find(' ', start);
    if (sp == std::string::npos) sp = name.size();
    parts.push_back(name.substr(start, sp - start));
    start = sp + 1;
  }
  return parts;
}
}  // namespace

bool register_command(Command cmd) {
  registry().push_back(std::move(cmd));
  return true;
}

const std::vector<Command>& commands() {
  return registry();
}

std::map<const CLI::App*, RunFn> add_commands(CLI::App& root) {
  std::map<const CLI::App*, RunFn> runs;
  for (const Command& c : commands()) {
    CLI::App* app = &root;
    for (const std::string& word : words_of(c.name)) {
      CLI::App* sub = nullptr;
      for (CLI::App* s : app->get_subcommands([](const CLI::App*) { return true; })) {
        if (s->get_name() == word) sub = s;
      }
      app = sub != nullptr ? sub : app->add_subcommand(word, "");
    }
    app->description(c.summary);
    RunFn run = c.setup(*app);
    for (CLI::Option* opt : app->get_options()) {
      if (opt->get_required()) opt->default_str("");  // no default to show
    }
    if (run) runs[app] = std::move(run);
  }
  return runs;
}

std::string dump_json(const Json& value, int indent) {
  return value.dump(indent, ' ', false, Json::error_handler_t::replace);
}

static void emit_human(const Json& value, const std::string& prefix) {
  if (value.is_object()) {
    for (const auto& [k, v] : value.items()) {
      std::string key = prefix.empty() ? k : prefix + "." + k;
      if (v.is_object() || (v.is_array() && !v.empty() && v.front().is_object())) {
        emit_human(v, key);
      } else {
        std::printf("%-28s %s\n", key.c_str(), dump_json(v).c_str());
      }
    }
  } else if (value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i) {
      emit_human(value[i], prefix + "[" + std::to_string(i) + "]");
    }
  } else {
    std::printf("%-28s %s\n", prefix.c_str(), dump_json(value).c_str());
  }
}

void emit(const Json& result, bool json) {
  if (json) {
    const std::string text = dump_json(result);
    std::fwrite(text.data(), 1, text.size(), stdout);
    std::fputc('\n', stdout);
  } else {
    emit_human(result, "");
  }
  std::fflush(stdout);
}

bool stderr_is_terminal() {
  return ::isatty(2) == 1;
}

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
