#include "dosekit/cli/json.hpp"

#include <cmath>
#include <cstdio>

namespace dosekit::cli {

Json& Json::set(const std::string& key, Json value) {
  auto& obj = std::get<Object>(m_value);
  for (auto& kv : obj) {
    if (kv.first == key) {
      kv.second = std::move(value);
      return *this;
    }
  }
  obj.emplace_back(key, std::move(value));
  return *this;
}

Json& Json::push(Json value) {
  std::get<Array>(m_value).push_back(std::move(value));
  return *this;
}

std::string Json::number(double d) {
  if (!std::isfinite(d)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", d);
  std::string s(buf);
  // Keep it a JSON number that reads back as a double, not an integer type.
  return s;
}

std::string json_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size() + 2);
  out.push_back('"');
  for (unsigned char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out.push_back(static_cast<char>(c));
        }
    }
  }
  out.push_back('"');
  return out;
}

std::string Json::dump(int indent) const {
  std::string out;
  dump_to(out, indent, 0);
  return out;
}

void Json::dump_to(std::string& out, int indent, int depth) const {
  auto newline = [&](int d) {
    if (indent >= 0) {
      out.push_back('\n');
      out.append(static_cast<std::size_t>(indent * d), ' ');
    }
  };
  if (std::holds_alternative<std::nullptr_t>(m_value)) {
    out += "null";
  } else if (auto b = std::get_if<bool>(&m_value)) {
    out += *b ? "true" : "false";
  } else if (auto i = std::get_if<std::int64_t>(&m_value)) {
    out += std::to_string(*i);
  } else if (auto d = std::get_if<double>(&m_value)) {
    out += number(*d);
  } else if (auto s = std::get_if<std::string>(&m_value)) {
    out += json_escape(*s);
  } else if (auto a = std::get_if<Array>(&m_value)) {
    out.push_back('[');
    for (std::size_t k = 0; k < a->size(); ++k) {
      if (k) out.push_back(',');
      newline(depth + 1);
      (*a)[k].dump_to(out, indent, depth + 1);
    }
    if (!a->empty()) newline(depth);
    out.push_back(']');
  } else if (auto o = std::get_if<Object>(&m_value)) {
    out.push_back('{');
    for (std::size_t k = 0; k < o->size(); ++k) {
      if (k) out.push_back(',');
      newline(depth + 1);
      out += json_escape((*o)[k].first);
      out += indent >= 0 ? ": " : ":";
      (*o)[k].second.dump_to(out, indent, depth + 1);
    }
    if (!o->empty()) newline(depth);
    out.push_back('}');
  }
}

}  // namespace dosekit::cli
