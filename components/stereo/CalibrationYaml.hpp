#pragma once
// CalibrationYaml: a strict reader of the OpenCV FileStorage YAML that calibration files are written
// in, exactly the shape cv::FileStorage's writer produces:
//   %YAML:1.0
//   ---
//   key: scalar                      (a number, a word, or one "quoted string")
//   key: !!opencv-matrix
//      rows: 3
//      cols: 3
//      dt: d
//      data: [ 1., 0., ...,          (a flow list of numbers over one or more indented lines)
//          ... ]
//   # comment lines
// Why not cv::FileStorage: its parser spins forever on some malformed files (fuzz_calibration: a NUL
// byte after "---"), and a corrupt calibration must be refused with a message, never hang the rover
// at start-up. OpenCV stays the writer and the reference this reader is tested against. Every loop is
// bounded by the text's length; capacities are fixed (no allocation); printable ASCII only.
// Integrity: the file ends with its checksum line (platform/base/TextChecksum.hpp: "# crc32: " and
// the CRC-32 of every byte before it, a comment, so cv::FileStorage still reads the file); it carries
// format_version: kCalibrationFormatVersion. Both writers add them; after a hand edit,
// `slipnav calibrate-stereo --stamp FILE` checks the shape and writes the checksum line again.
// Limits: at most kCalYamlMaxEntries top-level keys, matrices of at most kCalYamlMaxValues values
// (the largest calibration matrix is a 4x4 pose), no nested maps or sequences, no non-finite values.
#include <cstddef>

#include "platform/base/Status.hpp"

namespace slipnav {

constexpr int kCalYamlMaxEntries = 32;
constexpr int kCalYamlMaxValues = 16;
constexpr int kCalYamlMaxKeyChars = 31;
constexpr int kCalYamlMaxScalarChars = 63;
constexpr std::size_t kCalYamlMaxBytes = 64 * 1024;  // a calibration file is about 3 kB
constexpr std::size_t kCalYamlWhyChars = 128;
constexpr int kCalibrationFormatVersion = 1;

struct CalYamlEntry {
  char key[kCalYamlMaxKeyChars + 1] = {};
  bool is_matrix = false;
  char scalar[kCalYamlMaxScalarChars + 1] = {};  // a scalar's text, quotes removed
  bool quoted = false;                            // a "string": never read as a number
  int rows = 0;
  int cols = 0;
  char dt = 0;
  int count = 0;  // matrix values read so far
  double values[kCalYamlMaxValues] = {};
};

struct CalYamlDoc {
  int count = 0;
  CalYamlEntry entries[kCalYamlMaxEntries];
  char why[kCalYamlWhyChars] = {};  // "line N: reason" when parsing failed

  const CalYamlEntry* find(const char* key) const;
  // A scalar that is a whole integer in [lo, hi] / a finite number (not quoted: OpenCV reads "320"
  // as a string). False when absent or not one.
  bool integer(const char* key, long long lo, long long hi, long long* out) const;
  bool number(const char* key, double* out) const;
  // A matrix of exactly rows x cols values, copied row-major. False when absent or of another size.
  bool matrix(const char* key, int rows, int cols, double* out) const;
};

// Parses text[0, size). Ok, or BadData with doc->why set ("line N: reason").
Status parse_calibration_yaml(const char* text, std::size_t size, CalYamlDoc* doc);

// Ok when text's last line is a checksum line that matches the bytes before it; BadData when there is
// none, ChecksumMismatch when it differs (doc->why says which).
Status check_calibration_crc(const char* text, std::size_t size, CalYamlDoc* doc);

// Reads a whole file (at most kCalYamlMaxBytes), parses it, then checks its checksum line and its
// format_version. IoError when it cannot be opened or read, BadData when it is too large or
// malformed, ChecksumMismatch, VersionMismatch (doc->why says which).
Status read_calibration_yaml(const char* path, CalYamlDoc* doc);

// The writers' last step (ground, not the periodic path): parses the file at path and, when its shape
// is good, rewrites it ending with the checksum line of its content (replacing a checksum line that
// ends it already). BadData (doc->why set) leaves the file as it was.
Status stamp_calibration_crc(const char* path, CalYamlDoc* doc);

}  // namespace slipnav
