#include "platform/rover_can/DbcFile.hpp"

#include <cctype>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace slipnav::dbc {

namespace {

struct Cursor {
  const std::string& s;
  std::size_t i = 0;
  void skip_ws() {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  }
  bool eat(char c) {
    skip_ws();
    if (i < s.size() && s[i] == c) {
      ++i;
      return true;
    }
    return false;
  }
  std::string word() {  // identifier-like token
    skip_ws();
    const std::size_t b = i;
    while (i < s.size() && (std::isalnum(static_cast<unsigned char>(s[i])) || s[i] == '_')) ++i;
    return s.substr(b, i - b);
  }
  bool number(double& v) {
    skip_ws();
    const char* begin = s.c_str() + i;
    char* end = nullptr;
    v = std::strtod(begin, &end);
    if (end == begin) return false;
    i += static_cast<std::size_t>(end - begin);
    return true;
  }
  bool integer(long long& v) {
    skip_ws();
    const char* begin = s.c_str() + i;
    char* end = nullptr;
    v = std::strtoll(begin, &end, 10);
    if (end == begin) return false;
    i += static_cast<std::size_t>(end - begin);
    return true;
  }
  bool quoted(std::string& out) {
    skip_ws();
    if (i >= s.size() || s[i] != '"') return false;
    const std::size_t b = ++i;
    while (i < s.size() && s[i] != '"') ++i;
    if (i >= s.size()) return false;
    out = s.substr(b, i - b);
    ++i;
    return true;
  }
  bool at_end() {
    skip_ws();
    return i >= s.size();
  }
};

bool parse_signal(const std::string& line, Signal& sig) {
  Cursor c{line};
  if (c.word() != "SG_") return false;
  sig.name = c.word();
  if (sig.name.empty()) return false;
  c.skip_ws();
  if (c.i < line.size() && line[c.i] != ':') sig.multiplex = c.word();
  if (!c.eat(':')) return false;
  long long start = 0, len = 0;
  if (!c.integer(start) || !c.eat('|') || !c.integer(len) || !c.eat('@')) return false;
  if (c.i >= line.size()) return false;
  const char order = line[c.i++];
  if (order != '0' && order != '1') return false;
  if (c.i >= line.size()) return false;
  const char sign = line[c.i++];
  if (sign != '+' && sign != '-') return false;
  if (!c.eat('(') || !c.number(sig.factor) || !c.eat(',') || !c.number(sig.offset) || !c.eat(')')) return false;
  if (!c.eat('[') || !c.number(sig.min) || !c.eat('|') || !c.number(sig.max) || !c.eat(']')) return false;
  if (!c.quoted(sig.unit)) return false;
  while (!c.at_end()) {
    std::string r = c.word();
    if (r.empty()) {
      if (!c.eat(',')) return false;
      continue;
    }
    sig.receivers.push_back(r);
  }
  if (start < 0 || start > 511 || len < 1 || len > 64) return false;
  sig.start_bit = static_cast<int>(start);
  sig.length = static_cast<int>(len);
  sig.little_endian = order == '1';
  sig.is_signed = sign == '-';
  return true;
}

bool parse_message(const std::string& line, Message& msg) {
  Cursor c{line};
  if (c.word() != "BO_") return false;
  long long id = 0, dlc = 0;
  if (!c.integer(id) || id < 0 || id > 0xFFFFFFFFLL) return false;
  msg.name = c.word();
  if (msg.name.empty() || !c.eat(':') || !c.integer(dlc) || dlc < 0 || dlc > 64) return false;
  msg.transmitter = c.word();
  msg.extended = (static_cast<std::uint64_t>(id) & 0x80000000u) != 0;
  msg.id = static_cast<std::uint32_t>(id) & 0x1FFFFFFFu;
  msg.dlc = static_cast<int>(dlc);
  return true;
}

bool parse_values(const std::string& line, Database& db) {
  Cursor c{line};
  if (c.word() != "VAL_") return false;
  long long id = 0;
  if (!c.integer(id)) return false;
  const std::string sig = c.word();
  if (sig.empty()) return false;
  auto& table = db.value_tables[{static_cast<std::uint32_t>(id) & 0x1FFFFFFFu, sig}];
  while (!c.eat(';')) {
    long long v = 0;
    std::string label;
    if (!c.integer(v) || !c.quoted(label)) return false;
    table[v] = label;
  }
  return true;
}

std::string trim_left(const std::string& s) {
  std::size_t b = 0;
  while (b < s.size() && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  return s.substr(b);
}

bool starts_with(const std::string& s, const char* p) { return s.rfind(p, 0) == 0; }

}  // namespace

const Signal* Message::find(const std::string& signal_name) const {
  for (const auto& s : signals) {
    if (s.name == signal_name) return &s;
  }
  return nullptr;
}

const Message* Database::find(std::uint32_t id) const {
  for (const auto& m : messages) {
    if (m.id == id) return &m;
  }
  return nullptr;
}

bool parse_dbc(const std::string& text, Database& db, std::string* error) {
  std::istringstream in(text);
  std::string raw;
  int line_no = 0;
  Message* current = nullptr;
  auto fail = [&](const char* what) {
    if (error != nullptr) *error = std::string(what) + " at line " + std::to_string(line_no) + ": " + raw;
    return false;
  };
  while (std::getline(in, raw)) {
    ++line_no;
    if (!raw.empty() && raw.back() == '\r') raw.pop_back();
    const std::string line = trim_left(raw);
    if (line.empty()) continue;
    if (starts_with(line, "BO_ ")) {
      Message m;
      if (!parse_message(line, m)) return fail("malformed BO_");
      db.messages.push_back(m);
      current = &db.messages.back();
    } else if (starts_with(line, "SG_ ")) {
      Signal s;
      if (current == nullptr) return fail("SG_ outside a message");
      if (!parse_signal(line, s)) return fail("malformed SG_");
      current->signals.push_back(s);
    } else if (starts_with(line, "VAL_ ")) {
      if (!parse_values(line, db)) return fail("malformed VAL_");
    } else if (starts_with(line, "BU_:")) {
      std::istringstream nodes(line.substr(4));
      std::string n;
      while (nodes >> n) db.nodes.push_back(n);
    } else if (starts_with(line, "VERSION")) {
      Cursor c{line};
      c.word();
      c.quoted(db.version);
    } else {
      ++db.skipped_lines;
    }
  }
  return true;
}

bool load_dbc(const std::string& path, Database& db, std::string* error) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    if (error != nullptr) *error = "cannot open " + path;
    return false;
  }
  std::ostringstream ss;
  ss << f.rdbuf();
  return parse_dbc(ss.str(), db, error);
}

namespace {

// Visits the payload bit positions of a signal from its LSB (i = 0) upwards.
template <typename F>
bool for_each_bit(const Signal& s, int dlc, F&& f) {
  if (s.little_endian) {
    for (int i = 0; i < s.length; ++i) {
      const int bit = s.start_bit + i;
      if (bit >= dlc * 8) return false;
      f(i, bit);
    }
    return true;
  }
  // Motorola: walk from the MSB down; bit k of the walk is signal bit (length - 1 - k).
  int pos = s.start_bit;
  for (int k = 0; k < s.length; ++k) {
    if (pos < 0 || pos >= dlc * 8) return false;
    f(s.length - 1 - k, pos);
    pos = (pos % 8 == 0) ? pos + 15 : pos - 1;
  }
  return true;
}

}  // namespace

bool extract_raw(const Signal& s, const std::uint8_t* data, int dlc, std::uint64_t& raw) {
  std::uint64_t v = 0;
  const bool ok = for_each_bit(s, dlc, [&](int i, int bit) {
    const std::uint64_t b = (data[bit / 8] >> (bit % 8)) & 1u;
    v |= b << i;
  });
  if (ok) raw = v;
  return ok;
}

double raw_to_phys(const Signal& s, std::uint64_t raw) {
  double r = static_cast<double>(raw);
  if (s.is_signed && ((raw >> (s.length - 1)) & 1u)) {
    const std::uint64_t extended = s.length >= 64 ? raw : raw | (~std::uint64_t{0} << s.length);
    r = static_cast<double>(static_cast<std::int64_t>(extended));
  }
  return r * s.factor + s.offset;
}

bool extract_phys(const Signal& s, const std::uint8_t* data, int dlc, double& value) {
  std::uint64_t raw = 0;
  if (!extract_raw(s, data, dlc, raw)) return false;
  value = raw_to_phys(s, raw);
  return true;
}

bool insert_raw(const Signal& s, std::uint64_t raw, std::uint8_t* data, int dlc) {
  // Check first so a failed insertion leaves the payload untouched.
  if (!for_each_bit(s, dlc, [](int, int) {})) return false;
  return for_each_bit(s, dlc, [&](int i, int bit) {
    const std::uint8_t mask = static_cast<std::uint8_t>(1u << (bit % 8));
    if ((raw >> i) & 1u) {
      data[bit / 8] = static_cast<std::uint8_t>(data[bit / 8] | mask);
    } else {
      data[bit / 8] = static_cast<std::uint8_t>(data[bit / 8] & ~mask);
    }
  });
}

}  // namespace slipnav::dbc
