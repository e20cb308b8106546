#include "sim_io/stereo_tools/ImageList.hpp"

#include <cstring>

namespace slipnav::ground {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }
bool is_name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

// An element or key name as OpenCV takes it: a letter or '_', then letters, digits, '_'.
bool key_like(const std::string& key) {
  if (key.empty() || (key[0] >= '0' && key[0] <= '9')) return false;
  for (char ch : key) {
    if (!is_name_char(ch)) return false;
  }
  return true;
}

// A name written without quotes: a letter, '_' or '/' first, then only letters, digits and
// "_./-+=()" (and inner spaces in YAML). Anything else means something to one of the two syntaxes
// (numbers, escapes, YAML's indicators): such a name must be quoted.
bool plain_name(const std::string& name, bool spaces) {
  if (name.empty() || !(is_name_char(name[0]) || name[0] == '/') || (name[0] >= '0' && name[0] <= '9')) return false;
  for (char ch : name) {
    if (!is_name_char(ch) && std::strchr("_./-+=()", ch) == nullptr && !(spaces && ch == ' ')) return false;
  }
  return true;
}

// A cursor over the text that knows its line (for refusals).
class Cursor {
 public:
  Cursor(const std::string& text, std::string* error) : t_(text), error_(error) {}
  bool at_end() const { return p_ >= t_.size(); }
  char peek() const { return at_end() ? '\0' : t_[p_]; }
  std::size_t pos() const { return p_; }
  void skip_space() {
    while (!at_end() && is_space(t_[p_])) advance();
  }
  void advance() {
    if (t_[p_] == '\n') ++line_;
    ++p_;
  }
  bool take(const char* word) {
    const std::size_t n = std::strlen(word);
    if (t_.compare(p_, n, word) != 0) return false;
    for (std::size_t i = 0; i < n; ++i) advance();
    return true;
  }
  bool fail(const std::string& why) {
    if (error_ != nullptr) *error_ = "line " + std::to_string(line_) + ": " + why;
    return false;
  }
  const std::string& text() const { return t_; }

 private:
  const std::string& t_;
  std::string* error_;
  std::size_t p_ = 0;
  int line_ = 1;
};

bool add_name(Cursor& c, const std::string& name, std::vector<std::string>* names) {
  if (name.empty()) return c.fail("an empty file name");
  if (name.find('\t') != std::string::npos) return c.fail("a tab in a file name");
  if (name.size() > kImageListMaxNameChars) return c.fail("a file name longer than " + std::to_string(kImageListMaxNameChars));
  if (names->size() >= kImageListMaxNames) return c.fail("more than " + std::to_string(kImageListMaxNames) + " names");
  names->push_back(name);
  return true;
}

// A double-quoted name (the cursor on its opening quote); no line break, '<', '>', '&', '\'' or '\\' inside.
bool quoted(Cursor& c, std::string* out) {
  c.advance();
  const std::size_t begin = c.pos();
  while (!c.at_end() && c.peek() != '"') {
    const char ch = c.peek();
    if (ch == '\n' || ch == '\r') return c.fail("a quoted name without its closing quote");
    // (ch is never NUL here, which strchr would find: refused before parsing)
    if (std::strchr("<>&'\\", ch) != nullptr) return c.fail("a character XML would escape in a quoted name");
    c.advance();
  }
  if (c.at_end()) return c.fail("a quoted name without its closing quote");
  *out = c.text().substr(begin, c.pos() - begin);
  c.advance();
  return true;
}

// A tag's name up to '>' (the cursor after '<' or "</").
bool tag_name(Cursor& c, std::string* out) {
  const std::size_t begin = c.pos();
  while (!c.at_end() && is_name_char(c.peek())) c.advance();
  *out = c.text().substr(begin, c.pos() - begin);
  if (!key_like(*out) || !c.take(">")) return c.fail("a malformed tag");
  return true;
}

bool xml_items(Cursor& c, const std::string& element, std::vector<std::string>* names) {
  for (;;) {  // bounded: every pass consumes at least one character or returns
    c.skip_space();
    if (c.at_end()) return c.fail("<" + element + "> is not closed");
    std::string name;
    if (c.take("</")) {
      std::string closing;
      if (!tag_name(c, &closing)) return false;
      return closing == element ? true : c.fail("</" + closing + "> closes <" + element + ">");
    }
    if (c.peek() == '<') return c.fail("an element inside <" + element + ">: a list holds file names only");
    if (c.peek() == '"') {
      if (!quoted(c, &name)) return false;
      if (!c.at_end() && !is_space(c.peek()) && c.peek() != '<') return c.fail("no space after a quoted name");
    } else {
      const std::size_t begin = c.pos();
      while (!c.at_end() && !is_space(c.peek()) && c.peek() != '<') {
        if (std::strchr("&'>\"", c.peek()) != nullptr) return c.fail("a character XML would escape in a bare name");
        c.advance();
      }
      name = c.text().substr(begin, c.pos() - begin);
      if (!plain_name(name, false)) return c.fail("a bare name OpenCV would read otherwise: quote it");
    }
    if (!add_name(c, name, names)) return false;
  }
}

bool parse_xml(Cursor& c, std::vector<std::string>* names) {
  if (!c.take("<?xml version=\"1.0\"?>")) return c.fail("expected OpenCV's XML declaration <?xml version=\"1.0\"?>");
  c.skip_space();
  if (!c.take("<opencv_storage>")) return c.fail("expected <opencv_storage>");
  c.skip_space();
  std::string element;
  if (!c.take("<") || !tag_name(c, &element)) return c.fail("expected the list's element");
  if (!xml_items(c, element, names)) return false;
  c.skip_space();
  if (!c.take("</opencv_storage>")) return c.fail("expected </opencv_storage> after </" + element + ">");
  c.skip_space();
  return c.at_end() ? true : c.fail("text after </opencv_storage>");
}

// One "- name" item line of the YAML shape (text without its line break).
bool yaml_item(Cursor& c, const std::string& line, std::size_t indent, std::vector<std::string>* names) {
  if (line.find_first_not_of(' ') != indent || line.compare(indent, 2, "- ") != 0) return c.fail("expected '- file name' at the list's indent");
  std::size_t b = indent + 2;
  while (b < line.size() && line[b] == ' ') ++b;
  std::size_t e = line.size();
  while (e > b && (line[e - 1] == ' ' || line[e - 1] == '\t')) --e;
  std::string name = line.substr(b, e - b);
  if (name.size() >= 2 && name.front() == '"' && name.back() == '"') {
    name = name.substr(1, name.size() - 2);
    if (name.find_first_of("\"\\") != std::string::npos) return c.fail("a quote or backslash inside a quoted name");
  } else if (!plain_name(name, true)) {
    return c.fail("a bare name YAML would read otherwise: quote it");
  }
  return add_name(c, name, names);
}

bool parse_yaml(Cursor& c, std::vector<std::string>* names) {
  const std::string& t = c.text();
  std::size_t indent = std::string::npos;
  int stage = 0;  // 0: directive, 1: key, 2: items
  bool document_started = false;  // one "---" at most, before the key
  while (!c.at_end()) {  // bounded: one line a pass
    const std::size_t begin = c.pos();
    std::size_t end = t.find('\n', begin);
    if (end == std::string::npos) end = t.size();
    std::string line = t.substr(begin, end - begin);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find('\t') != std::string::npos) return c.fail("a tab: YAML forbids them");
    const bool blank = line.find_first_not_of(' ') == std::string::npos;
    bool good = true;
    if (stage == 0) {
      good = line.rfind("%YAML:1.", 0) == 0 || line.rfind("%YAML 1.", 0) == 0 || c.fail("expected %YAML:1.0");
      stage = 1;
    } else if (blank) {
    } else if (stage == 1 && line == "---" && !document_started) {
      document_started = true;
    } else if (stage == 1) {
      const std::size_t colon = line.find(':');
      good = colon != std::string::npos && key_like(line.substr(0, colon)) &&
             line.find_first_not_of(" \t", colon + 1) == std::string::npos;
      if (!good) return c.fail("expected the list's key alone on its line ('name:')");
      stage = 2;
    } else {
      if (indent == std::string::npos) indent = line.find_first_not_of(' ');
      if (indent == 0) return c.fail("list items must be indented under their key");
      good = yaml_item(c, line, indent, names);
    }
    if (!good) return false;
    while (c.pos() < end) c.advance();
    if (!c.at_end()) c.advance();
  }
  return stage == 2 ? true : c.fail("no list");
}

}  // namespace

bool parse_image_list(const std::string& text, std::vector<std::string>* names, std::string* error) {
  names->clear();
  Cursor c(text, error);
  if (text.size() > kImageListMaxBytes) return c.fail("more than " + std::to_string(kImageListMaxBytes) + " bytes");
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char ch = static_cast<unsigned char>(text[i]);
    if ((ch < 0x20 || ch > 0x7E) && !is_space(text[i])) {
      while (c.pos() < i) c.advance();
      return c.fail("a byte that is not printable ASCII");
    }
    if (ch == '\r' && (i + 1 == text.size() || text[i + 1] != '\n')) {  // OpenCV breaks lines there too
      while (c.pos() < i) c.advance();
      return c.fail("a carriage return that does not end a line");
    }
  }
  // The first byte says the syntax (as OpenCV decides it: nothing may come before it).
  bool ok = text.compare(0, 1, "%") == 0 ? parse_yaml(c, names)
            : text.compare(0, 1, "<") == 0 ? parse_xml(c, names)
                                            : c.fail("neither XML ('<' first) nor YAML ('%YAML' first)");
  if (ok && names->empty()) ok = c.fail("the list holds no names");
  if (!ok) names->clear();
  return ok;
}

}  // namespace slipnav::ground
