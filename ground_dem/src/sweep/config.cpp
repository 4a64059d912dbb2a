// SWEEP.toml reader (toml++), strict: every key known, every type checked, errors name the key.
#include "dosekit/dem/sweep/config.hpp"

#include <toml++/toml.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace dosekit::dem {

std::string canonical_value(const std::string& text) {
  if (text.empty()) return text;
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (end != begin + text.size() || errno == ERANGE || !std::isfinite(v)) return text;
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

namespace {

std::string where(const std::string& path, const toml::source_region& src) {
  return path + ":" + std::to_string(src.begin.line);
}

[[noreturn]] void bad(const std::string& path, const toml::node& node, const std::string& msg) {
  throw SweepConfigError(where(path, node.source()) + ": " + msg);
}

std::string get_string(const std::string& path, const std::string& key, const toml::node& node) {
  auto v = node.value<std::string>();
  if (!node.is_string() || !v) bad(path, node, "key '" + key + "' must be a string");
  return *v;
}

std::int64_t get_int(const std::string& path, const std::string& key, const toml::node& node,
                     std::int64_t min) {
  if (!node.is_integer()) bad(path, node, "key '" + key + "' must be an integer");
  const std::int64_t v = *node.value<std::int64_t>();
  if (v < min) bad(path, node, "key '" + key + "' must be >= " + std::to_string(min));
  return v;
}

double get_number(const std::string& path, const std::string& key, const toml::node& node) {
  if (!node.is_number()) bad(path, node, "key '" + key + "' must be a number");
  const double v = *node.value<double>();
  if (!std::isfinite(v)) bad(path, node, "key '" + key + "' must be finite");
  return v;
}

std::string scalar_text(const std::string& path, const std::string& key, const toml::node& node) {
  if (node.is_string()) return *node.value<std::string>();
  if (node.is_integer()) return std::to_string(*node.value<std::int64_t>());
  if (node.is_floating_point()) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", *node.value<double>());
    return buf;
  }
  if (node.is_boolean()) return *node.value<bool>() ? "true" : "false";
  bad(path, node, "key 'run." + key + "' must be a string, number or boolean");
}

}  // namespace

SweepConfig load_sweep_toml(const std::string& path,
                            const std::set<std::string>& allowed_run_flags) {
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    const auto& src = e.source();
    if (src.begin.line == 0) {
      throw SweepConfigError(path + ": cannot read sweep file: " + std::string(e.description()));
    }
    throw SweepConfigError(where(path, src) + ": " + std::string(e.description()));
  }
  SweepConfig cfg;
  for (auto&& [k, node] : root) {
    const std::string key(k.str());
    if (key == "scenario") {
      cfg.scenario = get_string(path, key, node);
    } else if (key == "g") {
      const toml::array* arr = node.as_array();
      if (arr == nullptr || arr->empty())
        bad(path, node, "key 'g' must be a non-empty array of numbers");
      std::vector<double> g;
      for (const toml::node& e : *arr) {
        const double v = get_number(path, "g", e);
        if (!(v > 0.0)) bad(path, e, "key 'g': every level must be > 0");
        g.push_back(v);
      }
      cfg.g_levels_m_s2 = g;
    } else if (key == "seeds") {
      cfg.seeds = get_int(path, key, node, 1);
    } else if (key == "seed_base") {
      cfg.seed_base = get_int(path, key, node, 0);
    } else if (key == "db") {
      cfg.db = get_string(path, key, node);
    } else if (key == "export") {
      cfg.export_csv = get_string(path, key, node);
    } else if (key == "beverloo_k") {
      const double v = get_number(path, key, node);
      if (v < 0.0) bad(path, node, "key 'beverloo_k' must be >= 0");
      cfg.beverloo_k = v;
    } else if (key == "run") {
      const toml::table* run = node.as_table();
      if (run == nullptr) bad(path, node, "key 'run' must be a table of run options");
      for (auto&& [rk, rnode] : *run) {
        const std::string name(rk.str());
        if (!allowed_run_flags.count(name)) {
          throw SweepConfigError(where(path, rk.source()) + ": unknown key 'run." +
                                 std::string(rk.str()) + "' (not a run option of dem sweep)");
        }
        cfg.run_flags[name] = canonical_value(scalar_text(path, std::string(rk.str()), rnode));
        cfg.run_flag_lines[name] = static_cast<std::int64_t>(rk.source().begin.line);
      }
    } else {
      throw SweepConfigError(where(path, k.source()) + ": unknown key '" + key + "'");
    }
  }
  return cfg;
}

}  // namespace dosekit::dem
