#pragma once
// YamlShape: checks that a rover.yaml text (comments already removed) has the shape the rover's
// configuration uses, before any YAML parser sees it: an optional "%YAML:1.0" directive and "---",
// then lines "key: value" or "key:" (opening a nested map of more-indented lines), at most
// kMaxDepth maps deep, keys [A-Za-z0-9_], values plain scalars (a number, a word, a path) or one
// quoted string, printable ASCII only, no tabs. Why: OpenCV's FileStorage YAML parser loops forever on
// some malformed texts (found by fuzz_rover_config: " in:J\n\n1mo-use \ntt"); the rover must
// refuse a bad file with a message, never hang at start-up, so the parser only ever gets texts of
// this small, regular shape. Everything is bounded by the text's length.
#include <cstddef>
#include <string>

namespace slipnav::config {

constexpr int kYamlMaxDepth = 3;                       // top level + two nested maps
constexpr std::size_t kYamlMaxBytes = 1u << 20;         // 1 MiB: a rover.yaml is a few kB
constexpr std::size_t kYamlMaxLineBytes = 4096;

// True when `text` has the shape above. Otherwise false with `why` = "line N: <reason>" (N counts
// the lines of `text`).
bool yaml_has_config_shape(const std::string& text, std::string& why);

}  // namespace slipnav::config
