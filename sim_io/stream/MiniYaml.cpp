#include "sim_io/stream/MiniYaml.hpp"

#include <sstream>

namespace slipnav::stream {

namespace {
std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t' || s[a] == '\r')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\r')) --b;
  return s.substr(a, b - a);
}
std::string unquote(const std::string& s) {
  if (s.size() >= 2 && ((s.front() == '"' && s.back() == '"') || (s.front() == '\'' && s.back() == '\''))) {
    return s.substr(1, s.size() - 2);
  }
  return s;
}
}  // namespace

const YamlValue* MiniYaml::find(const std::string& dotted) const {
  auto it = values_.find(dotted);
  return it == values_.end() ? nullptr : &it->second;
}

void MiniYaml::parse(const std::string& text, std::vector<std::pair<int, std::string>>& errors) {
  std::istringstream in(text);
  std::string raw;
  int lineno = 0;
  std::vector<std::pair<int, std::string>> stack;  // (indent, key)
  while (std::getline(in, raw)) {
    ++lineno;
    // strip comments outside quotes
    bool quoted = false;
    std::string line;
    for (char c : raw) {
      if (c == '"') quoted = !quoted;
      if (c == '#' && !quoted) break;
      line += c;
    }
    if (trim(line).empty()) continue;
    if (lineno == 1 && line.rfind("%YAML", 0) == 0) continue;
    if (trim(line) == "---") continue;
    std::size_t indent = 0;
    while (indent < line.size() && line[indent] == ' ') ++indent;
    if (indent < line.size() && line[indent] == '\t') {
      errors.emplace_back(lineno, "tab in indentation");
      continue;
    }
    const std::string body = trim(line);
    const std::size_t colon = body.find(':');
    if (colon == std::string::npos || colon == 0) {
      errors.emplace_back(lineno, "expected 'key: value', got '" + body + "'");
      continue;
    }
    const std::string key = trim(body.substr(0, colon));
    const std::string value = unquote(trim(body.substr(colon + 1)));
    while (!stack.empty() && stack.back().first >= static_cast<int>(indent)) stack.pop_back();
    std::string dotted;
    for (const auto& k : stack) dotted += k.second + ".";
    dotted += key;
    if (value.empty()) {
      stack.emplace_back(static_cast<int>(indent), key);
      continue;
    }
    if (values_.count(dotted) != 0) {
      errors.emplace_back(lineno, "duplicate key '" + dotted + "'");
      continue;
    }
    values_[dotted] = YamlValue{value, lineno};
  }
}

bool parse_yaml_list(const std::string& text, std::vector<std::string>& out) {
  const std::string t = trim(text);
  if (t.size() < 2 || t.front() != '[' || t.back() != ']') return false;
  out.clear();
  std::string cur;
  const std::string inner = t.substr(1, t.size() - 2);
  std::istringstream in(inner);
  while (std::getline(in, cur, ',')) {
    const std::string item = unquote(trim(cur));
    if (!item.empty()) out.push_back(item);
  }
  return true;
}

}  // namespace slipnav::stream
