#include "sim_io/config/YamlShape.hpp"

#include <array>
#include <cstring>
#include <string_view>

namespace slipnav::config {
namespace {

struct Line {
  std::size_t number = 0;  // 1-based
  std::string_view text;   // without the line break (and without a trailing '\r')
};

bool is_key_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

bool is_printable(char c) { return c >= 0x20 && c <= 0x7e; }

std::string_view trim_right(std::string_view s) {
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  return s;
}

std::string_view trim_left(std::string_view s) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  return s;
}

// A quoted string on one line: "..." or '...', no quote of its kind inside, no backslash escapes.
const char* check_quoted(std::string_view v) {
  const char q = v.front();
  if (v.size() < 2 || v.back() != q) return "a quoted value must end with its quote on the same line";
  for (std::size_t i = 1; i + 1 < v.size(); ++i) {
    if (v[i] == q) return "a quote inside a quoted value";
    if (v[i] == '\\') return "backslash escapes are not supported in quoted values";
  }
  return nullptr;
}

// A plain scalar: a number, a word or a path. No YAML indicator at its start (but '-' before a
// digit or '.', a negative number), no flow or mapping syntax inside.
const char* check_plain(std::string_view v) {
  static constexpr const char* kNoStart = "-?:,[]{}#&*!|>%@`";
  const bool negative_number = v.size() > 1 && v[0] == '-' && ((v[1] >= '0' && v[1] <= '9') || v[1] == '.');
  if (!negative_number && std::strchr(kNoStart, v.front()) != nullptr) {
    return "a value may not start with a YAML indicator (quote it)";
  }
  for (std::size_t i = 0; i < v.size(); ++i) {
    const char c = v[i];
    if (c == ',' || c == '[' || c == ']' || c == '{' || c == '}') return "lists and flow maps are not used here";
    if (c == ':' && (i + 1 == v.size() || v[i + 1] == ' ')) return "a second ':' on the line";
  }
  return nullptr;
}

const char* check_value(std::string_view v) {
  if (v.front() == '"' || v.front() == '\'') return check_quoted(v);
  return check_plain(v);
}

class ShapeChecker {
 public:
  explicit ShapeChecker(std::string& why) : why_(why) {}

  // One line of the text; false (with why_) when the shape is broken.
  bool line(const Line& l) {
    for (const char c : l.text) {
      // OpenCV's reader refuses tabs anywhere ("skipSpaces"); say so with the line.
      if (c == '\t') return fail(l, "a tab (separate and indent with spaces)");
      if (!is_printable(c)) return fail(l, "a byte that is not printable ASCII");
    }
    const std::string_view content = trim_right(l.text);
    if (trim_left(content).empty()) return true;  // blank (or a comment that was removed)
    if (content.front() == '%') return directive(l, content);
    seen_directive_ = true;  // a directive only on the first line
    if (content == "---") return document_start(l);
    seen_document_start_ = true;
    if (content == "...") return fail(l, "'...' (end of document) is not used here");
    return key_line(l, content);
  }

 private:
  bool fail(const Line& l, const char* reason) {
    why_ = "line " + std::to_string(l.number) + ": " + reason;
    return false;
  }

  bool directive(const Line& l, std::string_view content) {
    if (seen_directive_) return fail(l, "a '%' directive after the first line");
    seen_directive_ = true;
    if (content != "%YAML:1.0") return fail(l, "the only directive is %YAML:1.0");
    return true;
  }

  bool document_start(const Line& l) {
    if (seen_document_start_) return fail(l, "one document only ('---' once, before the first key)");
    seen_document_start_ = true;
    return true;
  }

  bool key_line(const Line& l, std::string_view content) {
    std::size_t indent = 0;
    while (indent < content.size() && content[indent] == ' ') ++indent;
    if (!place(l, indent)) return false;
    std::size_t k = indent;
    while (k < content.size() && is_key_char(content[k])) ++k;
    if (k == indent) return fail(l, "expected 'key: value' (a key of letters, digits and '_')");
    if (k == content.size() || content[k] != ':') return fail(l, "expected ':' after the key");
    const std::string_view value = trim_left(content.substr(k + 1));
    if (k + 1 < content.size() && value.size() == content.size() - k - 1) {
      return fail(l, "expected a blank after ':'");
    }
    opens_map_ = value.empty();
    if (value.empty()) return true;
    const char* bad = check_value(value);
    return bad == nullptr || fail(l, bad);
  }

  // Puts a key at `indent`: deeper only right after "key:", otherwise back to an open level.
  bool place(const Line& l, std::size_t indent) {
    if (depth_ == 0) {
      if (indent != 0) return fail(l, "the first key is indented");
      levels_[0] = 0;
      depth_ = 1;
      return true;
    }
    if (indent > levels_[depth_ - 1]) {
      if (!opens_map_) return fail(l, "indented more than the key above, which has a value");
      if (depth_ == kYamlMaxDepth) return fail(l, "maps nested deeper than the configuration uses");
      levels_[depth_] = indent;
      ++depth_;
      return true;
    }
    while (depth_ > 0 && indent < levels_[depth_ - 1]) --depth_;
    if (depth_ == 0 || indent != levels_[depth_ - 1]) return fail(l, "indentation matches no open map");
    return true;
  }

  std::string& why_;
  std::array<std::size_t, kYamlMaxDepth> levels_{};
  int depth_ = 0;
  bool opens_map_ = false;
  bool seen_directive_ = false;
  bool seen_document_start_ = false;
};

}  // namespace

bool yaml_has_config_shape(const std::string& text, std::string& why) {
  if (text.size() > kYamlMaxBytes) {
    why = "larger than " + std::to_string(kYamlMaxBytes) + " bytes";
    return false;
  }
  ShapeChecker checker(why);
  std::size_t start = 0;
  std::size_t number = 1;
  // One pass: each iteration consumes one line, so at most text.size() + 1 iterations.
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string_view s(text.data() + start, end - start);
    if (!s.empty() && s.back() == '\r') s.remove_suffix(1);
    if (s.size() > kYamlMaxLineBytes) {
      why = "line " + std::to_string(number) + ": longer than " + std::to_string(kYamlMaxLineBytes) + " bytes";
      return false;
    }
    if (!checker.line(Line{number, s})) return false;
    start = end + 1;
    ++number;
  }
  return true;
}

}  // namespace slipnav::config
