// `dosekit <command> [options]`: dispatches to the registered commands (src/cmd_*.cpp).
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "dosekit/cli/command.hpp"
#include "dosekit/cli/usage.hpp"

namespace {

void print_help() {
  std::printf("dosekit: granular flow in spacecraft dosing stations under low gravity\n\n");
  std::printf("usage: dosekit <command> [options] [--json]\n\ncommands:\n");
  for (const auto& c : dosekit::cli::commands()) {
    std::printf("  %-16s %s\n", c.name.c_str(), c.summary.c_str());
  }
  std::printf("\nEvery command takes --json (one JSON object on stdout). SI units throughout.\n");
  std::printf("Bad input: exit code 2 and one line on stderr naming the option.\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> words(argv + 1, argv + argc);
  if (words.empty() || words[0] == "--help" || words[0] == "-h" || words[0] == "help") {
    print_help();
    return words.empty() ? 2 : 0;
  }
  if (words[0] == "--version") {
    std::printf("dosekit %s\n", DOSEKIT_VERSION_STRING);
    return 0;
  }
  // Longest match of command words: "dem run" wins over "dem".
  const dosekit::cli::Command* best = nullptr;
  std::size_t best_words = 0;
  for (const auto& c : dosekit::cli::commands()) {
    std::vector<std::string> parts;
    std::size_t start = 0;
    while (start <= c.name.size()) {
      auto sp = c.name.find(' ', start);
      if (sp == std::string::npos) sp = c.name.size();
      parts.push_back(c.name.substr(start, sp - start));
      start = sp + 1;
    }
    if (parts.size() > words.size() || parts.size() <= best_words) continue;
    bool match = true;
    for (std::size_t i = 0; i < parts.size(); ++i) match = match && parts[i] == words[i];
    if (match) {
      best = &c;
      best_words = parts.size();
    }
  }
  if (best == nullptr) {
    std::fprintf(stderr, "dosekit: unknown command '%s' (see dosekit --help)\n", words[0].c_str());
    return 2;
  }
  std::vector<std::string> rest(words.begin() + static_cast<std::ptrdiff_t>(best_words), words.end());
  for (const auto& w : rest) {
    if (w == "--help" || w == "-h") {
      const char* u = dosekit::cli::command_usage(best->name);
      std::printf("%s\n\n%s\n", best->summary.c_str(), u ? u : ("dosekit " + best->name).c_str());
      return 0;
    }
  }
  try {
    return best->run(rest);
  } catch (const dosekit::cli::UsageError& e) {
    std::fprintf(stderr, "dosekit %s: %s\n", best->name.c_str(), e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dosekit %s: error: %s\n", best->name.c_str(), e.what());
    return 1;
  }
}
