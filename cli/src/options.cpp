#include "dosekit/cli/options.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>

namespace dosekit::cli {

double parse_double(const std::string& text, const std::string& what) {
  if (text.empty()) throw UsageError(what + ": expected a number, got an empty string");
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (end != begin + text.size()) {
    throw UsageError(what + ": expected a number, got '" + text + "'");
  }
  if (errno == ERANGE || !std::isfinite(v)) {
    throw UsageError(what + ": expected a finite number, got '" + text + "'");
  }
  return v;
}

std::int64_t parse_int(const std::string& text, const std::string& what) {
  std::int64_t v = 0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || ptr != text.data() + text.size() || text.empty()) {
    throw UsageError(what + ": expected an integer, got '" + text + "'");
  }
  return v;
}

std::vector<double> parse_double_list(const std::string& text, const std::string& what) {
  std::vector<double> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t comma = text.find(',', start);
    if (comma == std::string::npos) comma = text.size();
    out.push_back(parse_double(text.substr(start, comma - start), what));
    start = comma + 1;
  }
  return out;
}

std::string format_number(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

namespace {

/// The UsageError text of parse_double without its "<what>: " prefix (CLI11 adds the name).
std::string number_problem(const std::string& text, double* out) {
  try {
    const double v = parse_double(text, "");
    if (out != nullptr) *out = v;
    return "";
  } catch (const UsageError& e) {
    return std::string(e.what()).substr(2);
  }
}

std::string integer_problem(const std::string& text, std::int64_t* out) {
  try {
    const std::int64_t v = parse_int(text, "");
    if (out != nullptr) *out = v;
    return "";
  } catch (const UsageError& e) {
    return std::string(e.what()).substr(2);
  }
}

CLI::Validator number_rule(const std::string& desc, std::function<bool(double)> ok,
                           const std::string& must) {
  CLI::Validator v(
      [ok = std::move(ok), must](std::string& text) {
        double x = 0.0;
        if (auto p = number_problem(text, &x); !p.empty()) return p;
        return ok(x) ? std::string() : "must " + must + ", got " + text;
      },
      desc);
  return v;
}

}  // namespace

namespace check {

CLI::Validator number() {
  return {[](std::string& text) { return number_problem(text, nullptr); }, ""};
}

CLI::Validator integer() {
  return {[](std::string& text) { return integer_problem(text, nullptr); }, ""};
}

CLI::Validator positive() {
  return number_rule(
      "POSITIVE", [](double x) { return x > 0.0; }, "be > 0");
}

CLI::Validator non_negative() {
  return number_rule(
      "NONNEGATIVE", [](double x) { return x >= 0.0; }, "be >= 0");
}

CLI::Validator in_range(double lo, double hi, bool open) {
  const std::string range =
      (open ? "(" : "[") + format_number(lo) + ", " + format_number(hi) + (open ? ")" : "]");
  return number_rule(
      range, [lo, hi, open](double x) { return open ? (x > lo && x < hi) : (x >= lo && x <= hi); },
      "be in " + range);
}

CLI::Validator half_open(double lo, double hi) {
  const std::string range = "[" + format_number(lo) + ", " + format_number(hi) + ")";
  return number_rule(
      range, [lo, hi](double x) { return x >= lo && x < hi; }, "be in " + range);
}

CLI::Validator at_least(std::int64_t lo) {
  return {[lo](std::string& text) {
            std::int64_t x = 0;
            if (auto p = integer_problem(text, &x); !p.empty()) return p;
            return x >= lo ? std::string() : "must be >= " + std::to_string(lo) + ", got " + text;
          },
          ">=" + std::to_string(lo)};
}

CLI::Validator positive_list() {
  return {[](std::string& text) {
            try {
              for (double g : parse_double_list(text, "")) {
                if (!(g > 0.0)) return std::string("every level must be > 0, got ") + text;
              }
            } catch (const UsageError& e) {
              return std::string(e.what()).substr(2);
            }
            return std::string();
          },
          ""};
}

}  // namespace check

CLI::Option* add_double(CLI::App& app, const std::string& name, double& target,
                        const std::string& description) {
  const std::string fallback = format_number(target);
  return app
      .add_option_function<std::string>(
          name, [&target, name](const std::string& s) { target = parse_double(s, name); },
          description)
      ->type_name("NUM")
      ->check(check::number())
      ->default_str(fallback);
}

CLI::Option* add_double(CLI::App& app, const std::string& name, std::optional<double>& target,
                        const std::string& description) {
  return app
      .add_option_function<std::string>(
          name, [&target, name](const std::string& s) { target = parse_double(s, name); },
          description)
      ->type_name("NUM")
      ->check(check::number());
}

CLI::Option* add_int(CLI::App& app, const std::string& name, std::int64_t& target,
                     const std::string& description) {
  const std::string fallback = std::to_string(target);
  return app
      .add_option_function<std::string>(
          name, [&target, name](const std::string& s) { target = parse_int(s, name); }, description)
      ->type_name("INT")
      ->check(check::integer())
      ->default_str(fallback);
}

CLI::Option* add_int(CLI::App& app, const std::string& name, std::optional<std::int64_t>& target,
                     const std::string& description) {
  return app
      .add_option_function<std::string>(
          name, [&target, name](const std::string& s) { target = parse_int(s, name); }, description)
      ->type_name("INT")
      ->check(check::integer());
}

CLI::Option* add_string(CLI::App& app, const std::string& name, std::optional<std::string>& target,
                        const std::string& description) {
  return app.add_option_function<std::string>(
      name, [&target](const std::string& s) { target = s; }, description);
}

CLI::Option* add_json_flag(CLI::App& app, bool& target) {
  return app.add_flag("--json", target, "print exactly one JSON object on stdout");
}

namespace {

std::vector<const CLI::App*> parsed_chain(const CLI::App& root) {
  std::vector<const CLI::App*> chain{&root};
  for (;;) {
    const auto subs = chain.back()->get_subcommands();
    if (subs.empty()) break;
    chain.push_back(subs.front());
  }
  return chain;
}

std::string one_line(std::string s) {
  for (char& c : s) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return s;
}

std::string subcommand_names(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::App* s : app.get_subcommands([](const CLI::App*) { return true; })) {
    names.push_back(s->get_name());
  }
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += i + 1 == names.size() ? " or " : ", ";
    out += names[i];
  }
  return out;
}

}  // namespace

std::string parsed_command(const CLI::App& root) {
  std::string words;
  const auto chain = parsed_chain(root);
  for (std::size_t i = 1; i < chain.size(); ++i) {
    words += (i > 1 ? " " : "") + chain[i]->get_name();
  }
  return words;
}

const CLI::App& parsed_app(const CLI::App& root) {
  return *parsed_chain(root).back();
}

std::string parse_error_message(const CLI::App& root, const CLI::ParseError& e) {
  if (dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr) {
    for (const CLI::App* app : parsed_chain(root)) {
      const auto left = app->remaining(false);
      if (left.empty()) continue;
      const std::string& first = left.front();
      if (first.size() > 1 && first[0] == '-') {
        return "unknown option " + first.substr(0, first.find('='));
      }
      if (app == &root) return "unknown command '" + first + "' (see dosekit --help)";
      if (!app->get_subcommands([](const CLI::App*) { return true; }).empty()) {
        return "unknown subcommand '" + first + "' (" + subcommand_names(*app) + ")";
      }
      return "unexpected argument '" + first + "'";
    }
  }
  std::string msg = one_line(e.what());
  if (dynamic_cast<const CLI::ValidationError*>(&e) != nullptr) {
    // CLI11 writes "<option>: <validator's message>"; ours read "--g must be > 0, got -1".
    if (const auto at = msg.find(": must "); at != std::string::npos) msg.erase(at, 1);
  }
  return msg;
}

}  // namespace dosekit::cli
