#include "dosekit/cli/args.hpp"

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
  double v = std::strtod(begin, &end);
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

Args::Args(const std::vector<std::string>& argv, const std::set<std::string>& flags)
    : m_flag_names(flags) {
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& word = argv[i];
    if (word.size() > 2 && word.compare(0, 2, "--") == 0) {
      std::string name = word.substr(2);
      std::string value;
      bool inline_value = false;
      if (auto eq = name.find('='); eq != std::string::npos) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
        inline_value = true;
      }
      if (flags.count(name)) {
        if (inline_value) throw UsageError("--" + name + " takes no value");
        m_flags_given.insert(name);
        continue;
      }
      if (!inline_value) {
        if (i + 1 >= argv.size()) throw UsageError("--" + name + ": missing value");
        value = argv[++i];
      }
      if (m_values.count(name)) throw UsageError("--" + name + " given twice");
      m_values[name] = value;
    } else {
      m_positional.push_back(word);
    }
  }
}

bool Args::flag(const std::string& name) {
  m_used.insert(name);
  return m_flags_given.count(name) != 0;
}

std::optional<std::string> Args::opt_string(const std::string& name) {
  m_used.insert(name);
  auto it = m_values.find(name);
  if (it == m_values.end()) return std::nullopt;
  return it->second;
}

std::string Args::get_string(const std::string& name, const std::string& fallback) {
  return opt_string(name).value_or(fallback);
}

std::string Args::req_string(const std::string& name) {
  auto v = opt_string(name);
  if (!v) throw UsageError("missing required option --" + name);
  return *v;
}

std::optional<double> Args::opt_double(const std::string& name) {
  auto v = opt_string(name);
  if (!v) return std::nullopt;
  return parse_double(*v, "--" + name);
}

double Args::get_double(const std::string& name, double fallback) {
  return opt_double(name).value_or(fallback);
}

double Args::req_double(const std::string& name) {
  auto v = opt_double(name);
  if (!v) throw UsageError("missing required option --" + name);
  return *v;
}

static double check_positive(double v, const std::string& name) {
  if (!(v > 0.0)) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    throw UsageError("--" + name + " must be > 0, got " + buf);
  }
  return v;
}

double Args::req_positive(const std::string& name) { return check_positive(req_double(name), name); }

double Args::get_positive(const std::string& name, double fallback) {
  return check_positive(get_double(name, fallback), name);
}

std::optional<std::int64_t> Args::opt_int(const std::string& name) {
  auto v = opt_string(name);
  if (!v) return std::nullopt;
  return parse_int(*v, "--" + name);
}

std::int64_t Args::get_int(const std::string& name, std::int64_t fallback) {
  return opt_int(name).value_or(fallback);
}

std::string Args::get_choice(const std::string& name, const std::string& fallback,
                             const std::vector<std::string>& choices) {
  std::string v = get_string(name, fallback);
  for (const auto& c : choices) {
    if (c == v) return v;
  }
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : "|") + c;
  throw UsageError("--" + name + ": expected one of " + list + ", got '" + v + "'");
}

void Args::finish() const {
  for (const auto& kv : m_values) {
    if (!m_used.count(kv.first)) throw UsageError("unknown option --" + kv.first);
  }
  for (const auto& f : m_flags_given) {
    if (!m_used.count(f)) throw UsageError("unknown option --" + f);
  }
}

}  // namespace dosekit::cli
