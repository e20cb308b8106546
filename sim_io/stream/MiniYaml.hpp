#pragma once
// A small YAML subset for stream.yaml: nested maps by two-space indentation, "key: value" scalars,
// '#' comments, inline lists "[a, b]". Every value keeps its line number so errors can name it.
// Ground side only.
#include <map>
#include <string>
#include <vector>

namespace slipnav::stream {

struct YamlValue {
  std::string text;
  int line = 0;
};

class MiniYaml {
 public:
  // Parses text; malformed lines are returned in errors as (line, message) and skipped.
  void parse(const std::string& text, std::vector<std::pair<int, std::string>>& errors);
  bool has(const std::string& dotted) const { return values_.count(dotted) != 0; }
  const YamlValue* find(const std::string& dotted) const;
  const std::map<std::string, YamlValue>& values() const { return values_; }

 private:
  std::map<std::string, YamlValue> values_;
};

// "[a, b, c]" → {"a","b","c"}; false if not a bracketed list.
bool parse_yaml_list(const std::string& text, std::vector<std::string>& out);

}  // namespace slipnav::stream
