// `dosekit <command> [options]`: one CLI::App whose subcommands are the registered commands
// (src/cmd_*.cpp). Bad input: exit 2 and one line "dosekit <command>: <message>" on stderr.
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "dosekit/cli/command.hpp"

namespace {

void print_help() {
  std::printf("dosekit: granular flow in spacecraft dosing stations under low gravity\n\n");
  std::printf("usage: dosekit <command> [options] [--json]\n\ncommands:\n");
  for (const auto& c : dosekit::cli::commands()) {
    std::printf("  %-16s %s\n", c.name.c_str(), c.summary.c_str());
  }
  std::printf("\nEvery command takes --json (one JSON object on stdout). SI units throughout.\n");
  std::printf("Bad input: exit code 2 and one line on stderr naming the option.\n");
  std::printf("dosekit <command> --help lists the command's options.\n");
}

void usage_line(const std::string& command, const std::string& message) {
  std::fprintf(stderr, "dosekit%s%s: %s\n", command.empty() ? "" : " ", command.c_str(),
               message.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  namespace cli = dosekit::cli;
  const std::vector<std::string> words(argv + 1, argv + argc);
  if (words.empty() || words[0] == "--help" || words[0] == "-h" || words[0] == "help") {
    print_help();
    return words.empty() ? 2 : 0;
  }
  if (words[0] == "--version") {
    std::printf("dosekit %s\n", DOSEKIT_VERSION_STRING);
    return 0;
  }

  CLI::App app("granular flow in spacecraft dosing stations under low gravity", "dosekit");
  app.get_formatter()->column_width(32);
  const auto runs = cli::add_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    if (&cli::parsed_app(app) == &app) {
      print_help();
    } else {
      std::cout << app.help() << std::flush;
    }
    return 0;
  } catch (const CLI::ParseError& e) {
    usage_line(cli::parsed_command(app), cli::parse_error_message(app, e));
    return 2;
  } catch (const cli::UsageError& e) {
    usage_line(cli::parsed_command(app), e.what());
    return 2;
  }

  const CLI::App& cmd = cli::parsed_app(app);
  const std::string name = cli::parsed_command(app);
  const auto it = runs.find(&cmd);
  if (it == runs.end()) {
    std::string subs;
    for (const CLI::App* s : cmd.get_subcommands([](const CLI::App*) { return true; })) {
      subs += (subs.empty() ? "" : " or ") + s->get_name();
    }
    usage_line(name, "expected a subcommand: " + subs);
    return 2;
  }
  try {
    return it->second();
  } catch (const cli::UsageError& e) {
    usage_line(name, e.what());
    return 2;
  } catch (const std::exception& e) {
    usage_line(name, std::string("error: ") + e.what());
    return 1;
  }
}
