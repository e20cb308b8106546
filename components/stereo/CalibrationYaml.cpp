// The strict calibration YAML reader (see the header for the shape and why it is not cv::FileStorage).
#include "components/stereo/CalibrationYaml.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "platform/base/TextChecksum.hpp"

namespace slipnav {
namespace {

// The matrix fields in the order cv::FileStorage writes them, then the data list's continuation.
enum class MatrixField { Rows, Cols, Dt, Data, DataMore, Done };

struct Line {
  const char* p = nullptr;
  std::size_t len = 0;
  int number = 0;
};

struct Parser {
  CalYamlDoc* doc = nullptr;
  int line = 0;
  CalYamlEntry* matrix = nullptr;  // the matrix entry being read, or nullptr
  MatrixField field = MatrixField::Done;
  bool value_expected = false;  // inside data after '[' or ','
  std::size_t field_indent = 0;  // the indent of the matrix's "rows:" line: its fields all have it

  bool fail(const char* reason) {
    const int n = std::snprintf(doc->why, sizeof doc->why, "line %d: %s", line, reason);
    if (n < 0) doc->why[0] = '\0';
    return false;
  }
};

void set_why(CalYamlDoc* doc, const char* why) {
  std::strncpy(doc->why, why, sizeof doc->why - 1);
  doc->why[sizeof doc->why - 1] = '\0';
}

bool is_key_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}
bool is_word_char(char c) { return is_key_char(c) || c == '.' || c == '+' || c == '-' || c == '/'; }

// Printable ASCII, '\n', and '\r' only as part of "\r\n". A NUL or any control byte is refused here.
bool bytes_are_text(const char* text, std::size_t size, Parser* ps) {
  int line = 1;
  for (std::size_t i = 0; i < size; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    const bool crlf = c == '\r' && i + 1 < size && text[i + 1] == '\n';
    if (c == '\n') ++line;
    if (c == '\n' || crlf || (c >= 0x20 && c <= 0x7e)) continue;
    ps->line = line;
    char reason[48];
    const int n = std::snprintf(reason, sizeof reason, "byte 0x%02x is not printable text", c);
    return ps->fail(n > 0 ? reason : "a byte is not printable text");
  }
  return true;
}

// A number as cv::FileStorage writes it and reads it the same way: [+-] digits [. digits]
// [e [+-] digits], or [+-] . digits ...; finite. Refused, because OpenCV (the reference) reads them
// otherwise (fuzz_calibration): a leading zero before another digit (OpenCV reads "010" as octal 8
// and refuses "-08002"), an upper-case 'E' (it refuses "1E5"), and an integer (no '.', no 'e')
// outside int32 (it reads "12345678901234567890" as -1).
bool parse_number(const char* s, std::size_t len, double* out, const char** reason) {
  *reason = "not a number";
  if (len == 0 || len > 40) return false;
  std::size_t i = (s[0] == '+' || s[0] == '-') ? 1 : 0;
  if (i < len && s[i] == '.' && i + 1 < len && (s[i + 1] == 'N' || s[i + 1] == 'I' || s[i + 1] == 'n' || s[i + 1] == 'i')) {
    *reason = "a non-finite value";
    return false;
  }
  if (i + 1 < len && s[i] == '0' && s[i + 1] >= '0' && s[i + 1] <= '9') {
    *reason = "a number with a leading zero (read as octal by OpenCV)";
    return false;
  }
  std::size_t digits = 0;
  bool integer = true;
  while (i < len && s[i] >= '0' && s[i] <= '9') ++i, ++digits;
  if (i < len && s[i] == '.') {
    integer = false;
    ++i;
    while (i < len && s[i] >= '0' && s[i] <= '9') ++i, ++digits;
  }
  if (digits == 0) return false;
  if (i < len && s[i] == 'e') {
    integer = false;
    ++i;
    if (i < len && (s[i] == '+' || s[i] == '-')) ++i;
    std::size_t exp_digits = 0;
    while (i < len && s[i] >= '0' && s[i] <= '9') ++i, ++exp_digits;
    if (exp_digits == 0) return false;
  }
  if (i != len) return false;
  char buf[48];
  std::memcpy(buf, s, len);
  buf[len] = '\0';
  char* end = nullptr;
  const double v = std::strtod(buf, &end);
  if (end != buf + len) return false;
  if (!std::isfinite(v) || (integer && (v > 2147483647.0 || v < -2147483648.0))) {
    *reason = "a value out of range";
    return false;
  }
  *out = v;
  return true;
}

bool parse_int_text(const char* s, std::size_t len, long long lo, long long hi, long long* out) {
  std::size_t i = (len > 0 && (s[0] == '+' || s[0] == '-')) ? 1 : 0;
  if (i == len || len > 18) return false;  // 18 digits cannot overflow a long long
  if (i + 1 < len && s[i] == '0') return false;  // a leading zero: OpenCV reads it as octal
  long long v = 0;
  for (std::size_t k = i; k < len; ++k) {
    if (s[k] < '0' || s[k] > '9') return false;
    v = v * 10 + (s[k] - '0');
  }
  if (s[0] == '-') v = -v;
  if (v < lo || v > hi) return false;
  *out = v;
  return true;
}

std::size_t skip_spaces(const Line& l, std::size_t i) {
  while (i < l.len && l.p[i] == ' ') ++i;
  return i;
}

// Reads "name:" at l.p[i...]; on success *name_len is its length and the return is past the ':'.
bool read_key(const Line& l, std::size_t i, std::size_t* name_len) {
  if (i < l.len && l.p[i] >= '0' && l.p[i] <= '9') return false;  // cv::FileStorage refuses such keys
  std::size_t k = i;
  while (k < l.len && is_key_char(l.p[k])) ++k;
  if (k == i || k >= l.len || l.p[k] != ':') return false;
  *name_len = k - i;
  return true;
}

bool add_value(Parser* ps, const char* s, std::size_t len) {
  CalYamlEntry* m = ps->matrix;
  double v = 0.0;
  const char* reason = nullptr;
  if (!parse_number(s, len, &v, &reason)) return ps->fail(reason);
  if (m->count >= kCalYamlMaxValues) return ps->fail("a matrix of more values than a calibration holds (16)");
  m->values[m->count++] = v;
  ps->value_expected = false;
  return true;
}

bool close_matrix(Parser* ps) {
  const CalYamlEntry* m = ps->matrix;
  if (m->count != m->rows * m->cols) return ps->fail("the data list does not hold rows x cols values");
  ps->field = MatrixField::Done;
  ps->matrix = nullptr;
  return true;
}

// The data list from l.p[i...] to the line's end: values separated by ',', closed by ']'.
bool read_data(Parser* ps, const Line& l, std::size_t i) {
  for (i = skip_spaces(l, i); i < l.len; i = skip_spaces(l, i)) {
    if (l.p[i] == ']') {
      if (ps->value_expected && ps->matrix->count > 0) return ps->fail("a ',' before ']'");
      if (skip_spaces(l, i + 1) != l.len) return ps->fail("text after the data list's ']'");
      return close_matrix(ps);
    }
    if (!ps->value_expected) {
      if (l.p[i] != ',') return ps->fail("expected ',' or ']' between values");
      ps->value_expected = true;
      ++i;
      continue;
    }
    std::size_t k = i;
    while (k < l.len && l.p[k] != ',' && l.p[k] != ']' && l.p[k] != ' ') ++k;
    if (!add_value(ps, l.p + i, k - i)) return false;
    i = k;
  }
  if (!ps->value_expected) return ps->fail("a data line that ends without ',' or ']'");
  ps->field = MatrixField::DataMore;
  return true;
}

bool read_matrix_size(Parser* ps, const char* s, std::size_t len, int* out) {
  long long v = 0;
  if (!parse_int_text(s, len, 1, kCalYamlMaxValues, &v)) return ps->fail("rows / cols must be 1 to 16");
  *out = static_cast<int>(v);
  return true;
}

// One indented line of the matrix being read: rows, cols, dt, data (in that order), or data's
// continuation.
bool read_matrix_line(Parser* ps, const Line& l, std::size_t i) {
  // The fields of one map share an indent; cv::FileStorage, the reference, reads a flow list's
  // continuation only when it is indented at least two more than its key.
  if (ps->field == MatrixField::DataMore) {
    return i >= ps->field_indent + 2 ? read_data(ps, l, i)
                                     : ps->fail("a data line indented less than two more than 'data:'");
  }
  if (ps->field == MatrixField::Rows) ps->field_indent = i;
  if (i != ps->field_indent) return ps->fail("a matrix field indented unlike 'rows:'");
  static const char* const kNames[] = {"rows", "cols", "dt", "data"};
  const char* want = kNames[static_cast<int>(ps->field)];
  std::size_t name_len = 0;
  if (!read_key(l, i, &name_len) || name_len != std::strlen(want) || std::strncmp(l.p + i, want, name_len) != 0) {
    return ps->fail(ps->field == MatrixField::Rows ? "expected 'rows:'"
                    : ps->field == MatrixField::Cols ? "expected 'cols:'"
                    : ps->field == MatrixField::Dt   ? "expected 'dt:'"
                                                     : "expected 'data:'");
  }
  std::size_t v = i + name_len + 1;
  if (v >= l.len || l.p[v] != ' ') return ps->fail("expected a space after ':'");
  v = skip_spaces(l, v);
  std::size_t end = l.len;
  while (end > v && l.p[end - 1] == ' ') --end;
  CalYamlEntry* m = ps->matrix;
  switch (ps->field) {
    case MatrixField::Rows:
      if (!read_matrix_size(ps, l.p + v, end - v, &m->rows)) return false;
      ps->field = MatrixField::Cols;
      return true;
    case MatrixField::Cols:
      if (!read_matrix_size(ps, l.p + v, end - v, &m->cols)) return false;
      if (m->rows * m->cols > kCalYamlMaxValues) return ps->fail("a matrix of more values than a calibration holds (16)");
      ps->field = MatrixField::Dt;
      return true;
    case MatrixField::Dt:
      // Only 64-bit floats (what the writers write): OpenCV would round 'f' data to float and 'i'
      // data to integers, so the same text would give other numbers than this reader's.
      if (end - v != 1 || l.p[v] != 'd') return ps->fail("dt must be d (64-bit floats)");
      m->dt = l.p[v];
      ps->field = MatrixField::Data;
      return true;
    default:
      if (v >= l.len || l.p[v] != '[') return ps->fail("expected '[' to open the data list");
      ps->value_expected = true;
      return read_data(ps, l, v + 1);
  }
}

bool read_scalar(Parser* ps, const Line& l, std::size_t v, CalYamlEntry* e) {
  std::size_t end = l.len;
  while (end > v && l.p[end - 1] == ' ') --end;
  std::size_t from = v, to = end;
  if (end > v && l.p[v] == '"') {
    if (end - v < 2 || l.p[end - 1] != '"') return ps->fail("an unterminated quoted string");
    from = v + 1;
    to = end - 1;
    e->quoted = true;
    for (std::size_t k = from; k < to; ++k) {
      if (l.p[k] == '"' || l.p[k] == '\\') return ps->fail("a quote or backslash inside a quoted string");
    }
  } else {
    if (end == v) return ps->fail("a key without a value (nested maps are not part of a calibration)");
    for (std::size_t k = v; k < end; ++k) {
      if (!is_word_char(l.p[k])) return ps->fail("a value that is not a number, a word or a quoted string");
    }
    // OpenCV refuses a plain value that starts like a number and is not one ("745ce5e8", "1.5.3":
    // fuzz_calibration's comparison), so this reader does too.
    const char c = l.p[v];
    double number = 0.0;
    const char* reason = nullptr;
    if (((c >= '0' && c <= '9') || c == '+' || c == '-' || c == '.') && !parse_number(l.p + v, end - v, &number, &reason)) {
      return ps->fail("a value that starts like a number and is not one");
    }
  }
  if (to - from > static_cast<std::size_t>(kCalYamlMaxScalarChars)) return ps->fail("a value longer than 63 characters");
  std::memcpy(e->scalar, l.p + from, to - from);
  e->scalar[to - from] = '\0';
  return true;
}

// A top-level "key: value" or "key: !!opencv-matrix" line.
bool read_entry(Parser* ps, const Line& l) {
  CalYamlDoc* doc = ps->doc;
  std::size_t name_len = 0;
  if (!read_key(l, 0, &name_len)) return ps->fail("expected 'key: value' (a key is letters, digits, '_', not a digit first)");
  if (name_len > static_cast<std::size_t>(kCalYamlMaxKeyChars)) return ps->fail("a key longer than 31 characters");
  if (doc->count >= kCalYamlMaxEntries) return ps->fail("more keys than a calibration holds (32)");
  CalYamlEntry* e = &doc->entries[doc->count];
  *e = CalYamlEntry{};
  std::memcpy(e->key, l.p, name_len);
  if (doc->find(e->key) != nullptr) return ps->fail("a key given twice");
  std::size_t v = name_len + 1;
  if (v >= l.len || l.p[v] != ' ') return ps->fail("expected a space and a value after ':'");
  v = skip_spaces(l, v);
  if (v == l.len) return ps->fail("a key without a value (nested maps are not part of a calibration)");
  static const char kTag[] = "!!opencv-matrix";
  const std::size_t tag_len = sizeof kTag - 1;
  if (l.len - v >= tag_len && std::strncmp(l.p + v, kTag, tag_len) == 0 && skip_spaces(l, v + tag_len) == l.len) {
    e->is_matrix = true;
    ps->matrix = e;
    ps->field = MatrixField::Rows;
  } else if (l.p[v] == '!' || l.p[v] == '[' || l.p[v] == '{') {
    return ps->fail("only !!opencv-matrix and plain scalars are part of a calibration");
  } else if (!read_scalar(ps, l, v, e)) {
    return false;
  }
  ++doc->count;
  return true;
}

bool read_line(Parser* ps, const Line& l) {
  const std::size_t indent = skip_spaces(l, 0);
  if (indent == l.len || l.p[indent] == '#') return true;  // blank or comment
  if (indent > 0) {
    if (ps->matrix == nullptr) return ps->fail("an indented line outside a matrix");
    return read_matrix_line(ps, l, indent);
  }
  if (ps->matrix != nullptr) return ps->fail("a matrix that ends before its data list is closed");
  return read_entry(ps, l);
}

bool line_is(const Line& l, const char* s) { return l.len == std::strlen(s) && std::strncmp(l.p, s, l.len) == 0; }

}  // namespace

const CalYamlEntry* CalYamlDoc::find(const char* key) const {
  for (int i = 0; i < count && i < kCalYamlMaxEntries; ++i) {
    if (std::strncmp(entries[i].key, key, sizeof entries[i].key) == 0) return &entries[i];
  }
  return nullptr;
}

bool CalYamlDoc::integer(const char* key, long long lo, long long hi, long long* out) const {
  const CalYamlEntry* e = find(key);
  return e != nullptr && !e->is_matrix && !e->quoted && parse_int_text(e->scalar, std::strlen(e->scalar), lo, hi, out);
}

bool CalYamlDoc::number(const char* key, double* out) const {
  const CalYamlEntry* e = find(key);
  const char* reason = nullptr;
  return e != nullptr && !e->is_matrix && !e->quoted && parse_number(e->scalar, std::strlen(e->scalar), out, &reason);
}

bool CalYamlDoc::matrix(const char* key, int rows, int cols, double* out) const {
  const CalYamlEntry* e = find(key);
  if (e == nullptr || !e->is_matrix || e->rows != rows || e->cols != cols || e->count != rows * cols) return false;
  for (int i = 0; i < e->count; ++i) out[i] = e->values[i];
  return true;
}

Status parse_calibration_yaml(const char* text, std::size_t size, CalYamlDoc* doc) {
  if (text == nullptr || doc == nullptr) return Status::InvalidArgument;
  doc->count = 0;
  doc->why[0] = '\0';
  Parser ps;
  ps.doc = doc;
  if (size > kCalYamlMaxBytes) {
    set_why(doc, "larger than a calibration file can be (64 KiB)");
    return Status::BadData;
  }
  if (!bytes_are_text(text, size, &ps)) return Status::BadData;
  std::size_t pos = 0;
  // Each pass consumes at least one byte, so the loop ends within size + 1 passes.
  for (std::size_t pass = 0; pos < size && pass <= size; ++pass) {
    Line l;
    l.p = text + pos;
    const void* nl = std::memchr(l.p, '\n', size - pos);
    l.len = nl != nullptr ? static_cast<std::size_t>(static_cast<const char*>(nl) - l.p) : size - pos;
    pos += l.len + 1;
    if (l.len > 0 && l.p[l.len - 1] == '\r') --l.len;
    ps.line = static_cast<int>(pass) + 1;
    bool good = true;
    if (pass == 0) {
      good = line_is(l, "%YAML:1.0") || line_is(l, "%YAML 1.0") || ps.fail("expected the '%YAML:1.0' directive");
    } else if (pass == 1) {
      good = line_is(l, "---") || ps.fail("expected '---' after the directive");
    } else {
      good = read_line(&ps, l);
    }
    if (!good) return Status::BadData;
  }
  const bool complete = ps.line >= 2 ? ps.matrix == nullptr || ps.fail("the file ends inside a matrix")
                                     : ps.fail("expected '%YAML:1.0' and '---'");
  return complete ? Status::Ok : Status::BadData;
}

namespace {

// One file's bytes, at most kCalYamlMaxBytes + 1 (one more than the limit tells a file of exactly
// the limit from a larger one). Static: 64 KiB is too much for a thread's stack, and calibration is
// read at init, or written by a ground tool, by one caller at a time.
struct FileBytes {
  char data[kCalYamlMaxBytes + 2 + kTextCrcLineChars];  // + room for stamp_text
  std::size_t size;
};
FileBytes g_file;

Status read_file(const char* path, CalYamlDoc* doc) {
  std::FILE* f = std::fopen(path, "rb");
  if (f == nullptr) {
    set_why(doc, "cannot be opened");
    return Status::IoError;
  }
  g_file.size = std::fread(g_file.data, 1, kCalYamlMaxBytes + 1, f);
  const bool read_error = std::ferror(f) != 0;
  if (std::fclose(f) != 0 || read_error) {
    set_why(doc, "cannot be read");
    return Status::IoError;
  }
  return Status::Ok;
}

Status check_version(CalYamlDoc* doc) {
  long long version = 0;
  if (!doc->integer("format_version", 0, 1 << 30, &version)) {
    set_why(doc, "no format_version");
    return Status::BadData;
  }
  if (version != kCalibrationFormatVersion) {
    char why[kCalYamlWhyChars];
    const int n = std::snprintf(why, sizeof why, "format_version %lld, this software reads version %d", version,
                                kCalibrationFormatVersion);
    set_why(doc, n > 0 ? why : "another format_version");
    return Status::VersionMismatch;
  }
  return Status::Ok;
}

}  // namespace

Status check_calibration_crc(const char* text, std::size_t size, CalYamlDoc* doc) {
  if (text == nullptr || doc == nullptr) return Status::InvalidArgument;
  const TextCrc crc = text_crc(text, size);
  if (!crc.present) {
    set_why(doc, "the last line is not '# crc32: <8 hex digits>' (stamp it: calibrate-stereo --stamp)");
    return Status::BadData;
  }
  if (crc.matches()) return Status::Ok;
  char why[kCalYamlWhyChars];
  const int n = std::snprintf(why, sizeof why, "checksum %08x in the file, %08x of its content", crc.stored, crc.content);
  set_why(doc, n > 0 ? why : "checksum mismatch");
  return Status::ChecksumMismatch;
}

namespace {
// The file into g_file, its shape checked into doc (both callers below need the two).
Status read_and_parse(const char* path, CalYamlDoc* doc) {
  if (path == nullptr || doc == nullptr) return Status::InvalidArgument;
  doc->count = 0;
  const Status read = read_file(path, doc);
  return ok(read) ? parse_calibration_yaml(g_file.data, g_file.size, doc) : read;
}
}  // namespace

Status read_calibration_yaml(const char* path, CalYamlDoc* doc) {
  const Status shape = read_and_parse(path, doc);
  if (!ok(shape)) return shape;
  const Status crc = check_calibration_crc(g_file.data, g_file.size, doc);
  return ok(crc) ? check_version(doc) : crc;
}

Status stamp_calibration_crc(const char* path, CalYamlDoc* doc) {
  const Status shape = read_and_parse(path, doc);
  if (!ok(shape)) return shape;
  const std::size_t size = stamp_text(g_file.data, g_file.size, sizeof g_file.data);
  std::FILE* f = size == 0 ? nullptr : std::fopen(path, "wb");  // never truncate what cannot be stamped
  if (f == nullptr) {
    if (f != nullptr) static_cast<void>(std::fclose(f));
    set_why(doc, "cannot be written");
    return Status::IoError;
  }
  const bool written = std::fwrite(g_file.data, 1, size, f) == size;
  if (std::fclose(f) != 0 || !written) {
    set_why(doc, "cannot be written");
    return Status::IoError;
  }
  return Status::Ok;
}

}  // namespace slipnav
