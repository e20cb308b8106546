// CalibrationYaml: reads what cv::FileStorage writes bit for bit (OpenCV is the reference), refuses
// every other shape with the line it stopped at, and never hangs where OpenCV's parser does.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "components/stereo/CalibrationYaml.hpp"
#include "components/stereo/StereoCalibration.hpp"
#include "platform/base/TextChecksum.hpp"
#include "components/stereo/test/ExampleCalibration.hpp"

namespace slipnav {
namespace {

Status parse(const std::string& text, CalYamlDoc* doc) { return parse_calibration_yaml(text.data(), text.size(), doc); }

std::string write_file(const std::string& name, const std::string& bytes) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  EXPECT_NE(f, nullptr) << path;
  if (f == nullptr) return path;
  EXPECT_EQ(std::fwrite(bytes.data(), 1, bytes.size(), f), bytes.size());
  EXPECT_EQ(std::fclose(f), 0);
  return path;
}

// Finite doubles of every exponent (raw random bits), and the edge values.
std::vector<double> awkward_doubles(std::uint64_t seed, int n) {
  std::mt19937_64 rng(seed);
  std::vector<double> v = {0.0, 1.0, -1.0, 0.1, 1e-310, std::numeric_limits<double>::min(),
                           std::numeric_limits<double>::max(), -std::numeric_limits<double>::max(), 246.37839421033325};
  while (static_cast<int>(v.size()) < n) {
    const std::uint64_t bits = rng();
    double d = 0.0;
    std::memcpy(&d, &bits, sizeof d);
    if (std::isfinite(d)) v.push_back(d);
  }
  return v;
}

TEST(CalibrationYaml, ReadsWhatOpenCvWritesBitForBit) {
  const std::vector<double> values = awkward_doubles(7, 16 * 40);
  const int shapes[][2] = {{3, 3}, {1, 5}, {1, 8}, {3, 1}, {4, 4}};
  for (int file = 0; file < 8; ++file) {
    cv::FileStorage out(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    out << "format_version" << 1 << "image_width" << 320 << "rms_px" << values[static_cast<std::size_t>(file) + 4];
    out << "camera" << "left-nav_cam.1";
    out.writeComment("a comment line, as write_calibration writes one");
    for (int m = 0; m < 5; ++m) {
      cv::Mat mat(shapes[m][0], shapes[m][1], CV_64F);
      for (int i = 0; i < static_cast<int>(mat.total()); ++i) {
        mat.at<double>(i / mat.cols, i % mat.cols) = values[static_cast<std::size_t>((file * 5 + m) * 16 + i) % values.size()];
      }
      out << ("M" + std::to_string(m)) << mat;
    }
    const std::string text = out.releaseAndGetString();
    CalYamlDoc doc;
    ASSERT_EQ(parse(text, &doc), Status::Ok) << doc.why << "\n" << text;
    cv::FileStorage in(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    for (int m = 0; m < 5; ++m) {
      const std::string key = "M" + std::to_string(m);
      cv::Mat ref;
      in[key] >> ref;
      double got[16];
      ASSERT_TRUE(doc.matrix(key.c_str(), shapes[m][0], shapes[m][1], got)) << key;
      for (int i = 0; i < static_cast<int>(ref.total()); ++i) {
        const double want = ref.at<double>(i / ref.cols, i % ref.cols);
        EXPECT_EQ(std::memcmp(&got[i], &want, sizeof want), 0) << key << "[" << i << "] " << got[i] << " vs OpenCV " << want;
      }
    }
    long long width = 0;
    double rms = 0.0;
    EXPECT_TRUE(doc.integer("image_width", 1, 1 << 16, &width));
    EXPECT_EQ(width, static_cast<int>(in["image_width"]));
    ASSERT_TRUE(doc.number("rms_px", &rms));
    const double rms_ref = static_cast<double>(in["rms_px"]);
    EXPECT_EQ(std::memcmp(&rms, &rms_ref, sizeof rms), 0) << rms << " vs " << rms_ref;
    ASSERT_NE(doc.find("camera"), nullptr);
    EXPECT_EQ(std::string(doc.find("camera")->scalar), static_cast<std::string>(in["camera"]));
  }
}

struct Malformed {
  const char* text;
  const char* why;  // what doc.why must contain
};

TEST(CalibrationYaml, RefusesEveryOtherShapeWithTheLineItStoppedAt) {
  const std::string head = "%YAML:1.0\n---\n";
  const std::string mat = "K1: !!opencv-matrix\n   rows: 1\n   cols: 2\n   dt: d\n";
  const Malformed cases[] = {
      {"", "line 0: expected '%YAML:1.0' and '---'"},
      {"%YAML:1.0\n", "line 1: expected '%YAML:1.0' and '---'"},
      {"%YAML:1.1\n---\n", "line 1: expected the '%YAML:1.0'"},
      {"%YAML:1.0\nK: 1\n", "line 2: expected '---'"},
      {"%YAML:1.0\n---\na:\tb\n", "line 3: byte 0x09"},
      {"%YAML:1.0\n---\na: 1\rb: 2\n", "line 3: byte 0x0d"},
      {"%YAML:1.0\n---\na: \xc3\xa9\n", "line 3: byte 0xc3"},
      {"%YAML:1.0\n---\na: 1\na: 2\n", "line 4: a key given twice"},
      {"%YAML:1.0\n---\n1a: 2\n", "line 3: expected 'key: value'"},
      {"%YAML:1.0\n---\na:\n  b: 1\n", "line 3: expected a space and a value"},
      {"%YAML:1.0\n---\na:   \n", "line 3: a key without a value"},
      {"%YAML:1.0\n---\na: [ 1, 2 ]\n", "line 3: only !!opencv-matrix"},
      {"%YAML:1.0\n---\na: !!opencv-nd-matrix\n", "line 3: only !!opencv-matrix"},
      {"%YAML:1.0\n---\na: 1 # note\n", "line 3: a value that is not"},
      {"%YAML:1.0\n---\na: \"b\"c\"\n", "line 3: a quote or backslash"},
      {"%YAML:1.0\n---\na: \"bc\n", "line 3: an unterminated quoted string"},
      {"%YAML:1.0\n---\n  a: 1\n", "line 3: an indented line outside a matrix"},
      {"%YAML:1.0\n---\nK1: !!opencv-matrix\n   cols: 3\n", "line 4: expected 'rows:'"},
      {"%YAML:1.0\n---\nK1: !!opencv-matrix\n   rows: 0\n", "line 4: rows / cols must be 1 to 16"},
      {"%YAML:1.0\n---\nK1: !!opencv-matrix\n   rows: 5\n   cols: 4\n", "line 5: a matrix of more values"},
      {"%YAML:1.0\n---\nK1: !!opencv-matrix\n   rows: 1\n   cols: 1\n   dt: 3d\n", "line 6: dt must be"},
      {"%YAML:1.0\n---\nK1: !!opencv-matrix\n   rows: 1\n   cols: 1\n   dt: f\n", "line 6: dt must be d"},
      {"%YAML:1.0\n---\nK1: !!opencv-matrix\n   rows: 1\n   cols: 2\nT: 1\n", "line 6: a matrix that ends before"},
      {"%YAML:1.0\n---\nK1: !!opencv-matrix\n   rows: 1\n   cols: 2\n   dt: d\n", "line 6: the file ends inside a matrix"},
  };
  for (const Malformed& c : cases) {
    CalYamlDoc doc;
    EXPECT_EQ(parse(c.text, &doc), Status::BadData) << c.text;
    EXPECT_NE(std::string(doc.why).find(c.why), std::string::npos) << "text:\n" << c.text << "\nwhy: " << doc.why;
  }
  const Malformed data_cases[] = {
      {"   data: [ 1., 2. ]\n", nullptr},
      {"   data: 1., 2.\n", "line 7: expected '['"},
      {"   data: [ 1., 2., 3. ]\n", "line 7: the data list does not hold"},
      {"   data: [ 1. ]\n", "line 7: the data list does not hold"},
      {"   data: [ 1., ]\n", "line 7: a ',' before ']'"},
      {"   data: [ 1. 2. ]\n", "line 7: expected ',' or ']'"},
      {"   data: [ 1., 2. ] x\n", "line 7: text after"},
      {"   data: [ 1.,\n     2. ]\n", nullptr},
      {"   data: [ 1.,\n    2. ]\n", "line 8: a data line indented less than two more"},
      {"    data: [ 1., 2. ]\n", "line 7: a matrix field indented unlike"},
      {"   data: [ 1.\n   , 2. ]\n", "line 7: a data line that ends without"},
      {"   data: [ 1., .Nan ]\n", "line 7: a non-finite value"},
      {"   data: [ 1., -.Inf ]\n", "line 7: a non-finite value"},
      {"   data: [ 1., 1e999 ]\n", "line 7: a value out of range"},
      {"   data: [ 1., 0x10 ]\n", "line 7: not a number"},
      {"   data: [ 1., 1e ]\n", "line 7: not a number"},
      {"   data: [ 1., . ]\n", "line 7: not a number"},
      // What OpenCV reads otherwise than strtod (fuzz_calibration's comparison found "-08002").
      {"   data: [ 1., 010 ]\n", "line 7: a number with a leading zero"},
      {"   data: [ 1., -08002 ]\n", "line 7: a number with a leading zero"},
      {"   data: [ 1., 00.5 ]\n", "line 7: a number with a leading zero"},
      {"   data: [ 0., 0.5 ]\n", nullptr},
      {"   data: [ 1., 1E5 ]\n", "line 7: not a number"},
      {"   data: [ 1., 12345678901234567890 ]\n", "line 7: a value out of range"},
      {"   data: [ 1., 2147483648 ]\n", "line 7: a value out of range"},
      {"   data: [ -2147483648, 2147483647 ]\n", nullptr},
      {"   data: [ 1., 2147483648. ]\n", nullptr},
  };
  for (const Malformed& c : data_cases) {
    CalYamlDoc doc;
    const std::string text = head + mat + c.text;
    const Status s = parse(text, &doc);
    if (c.why == nullptr) {
      EXPECT_EQ(s, Status::Ok) << text << "\nwhy: " << doc.why;
      continue;
    }
    EXPECT_EQ(s, Status::BadData) << text;
    EXPECT_NE(std::string(doc.why).find(c.why), std::string::npos) << "text:\n" << text << "\nwhy: " << doc.why;
  }
}

// A quoted "320" is a string to OpenCV: never an integer or a number here either; a plain value
// that starts like a number must be one.
TEST(CalibrationYaml, AQuotedScalarIsNotANumber) {
  CalYamlDoc doc;
  ASSERT_EQ(parse("%YAML:1.0\n---\nw: \"320\"\nv: 320\n", &doc), Status::Ok) << doc.why;
  long long v = 0;
  double d = 0.0;
  EXPECT_FALSE(doc.integer("w", 0, 1000, &v));
  EXPECT_FALSE(doc.number("w", &d));
  EXPECT_TRUE(doc.integer("v", 0, 1000, &v));
  EXPECT_EQ(v, 320);
  // Plain values OpenCV refuses or reads otherwise: refused here too.
  for (const char* value : {"010", "745ce5e8", "1.5.3", "-.x", "+1E5"}) {
    EXPECT_EQ(parse(std::string("%YAML:1.0\n---\nz: ") + value + "\n", &doc), Status::BadData) << value;
    EXPECT_NE(std::string(doc.why).find("line 3: a value that starts like a number"), std::string::npos) << doc.why;
  }
  EXPECT_EQ(parse("%YAML:1.0\n---\nz: -\n", &doc), Status::BadData);
}

TEST(CalibrationYaml, CapacitiesAreRefusedNotOverrun) {
  std::string many = "%YAML:1.0\n---\n";
  for (int i = 0; i <= kCalYamlMaxEntries; ++i) many += "k" + std::to_string(i) + ": 1\n";
  CalYamlDoc doc;
  EXPECT_EQ(parse(many, &doc), Status::BadData);
  EXPECT_NE(std::string(doc.why).find("line 35: more keys"), std::string::npos) << doc.why;
  EXPECT_EQ(parse("%YAML:1.0\n---\n" + std::string(32, 'k') + ": 1\n", &doc), Status::BadData);
  EXPECT_NE(std::string(doc.why).find("a key longer than 31"), std::string::npos) << doc.why;
  EXPECT_EQ(parse("%YAML:1.0\n---\nk: " + std::string(64, 'v') + "\n", &doc), Status::BadData);
  EXPECT_NE(std::string(doc.why).find("longer than 63"), std::string::npos) << doc.why;
  const std::string big = "%YAML:1.0\n---\n" + std::string(kCalYamlMaxBytes, '#');
  EXPECT_EQ(parse(big, &doc), Status::BadData);
  EXPECT_NE(std::string(doc.why).find("larger than"), std::string::npos) << doc.why;
  EXPECT_EQ(read_calibration_yaml(write_file("calibration_big.yaml", big).c_str(), &doc), Status::BadData);
  EXPECT_EQ(read_calibration_yaml((::testing::TempDir() + "/no-such-calibration.yaml").c_str(), &doc), Status::IoError);
}

std::string read_text(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  EXPECT_NE(f, nullptr) << path;
  if (f == nullptr) return {};
  std::string text(1 << 16, '\0');
  text.resize(std::fread(&text[0], 1, text.size(), f));
  EXPECT_EQ(std::fclose(f), 0);
  return text;
}

// Both writers end the file with its checksum line and carry format_version; a byte changed, the line
// removed or another version is refused, naming what; --stamp's function makes an edit loadable again.
TEST(CalibrationYaml, ChecksumLineAndVersionAreWrittenAndChecked) {
  const std::string path = ::testing::TempDir() + "/calibration_crc.yaml";
  ASSERT_EQ(save_stereo_calibration(path.c_str(), test::example_calibration()), Status::Ok);
  const std::string good = read_text(path);
  ASSERT_GT(good.size(), 30u);
  EXPECT_EQ(good.compare(good.rfind('\n', good.size() - 2) + 1, 9, kTextCrcPrefix), 0) << good;
  StereoCalibration cal;
  CalYamlDoc doc;
  ASSERT_EQ(load_stereo_calibration(path.c_str(), &cal), Status::Ok);
  std::string edited = good;
  const std::size_t k1 = edited.find("4.0050000000000000e+02");
  ASSERT_NE(k1, std::string::npos) << good;
  edited[k1 + 4] = '6';  // 400.5 -> 400.6: a valid file, but not the one that was written
  EXPECT_EQ(load_stereo_calibration(write_file("calibration_crc.yaml", edited).c_str(), &cal), Status::ChecksumMismatch);
  EXPECT_EQ(read_calibration_yaml(path.c_str(), &doc), Status::ChecksumMismatch);
  EXPECT_NE(std::string(doc.why).find("in the file,"), std::string::npos) << doc.why;
  ASSERT_EQ(stamp_calibration_crc(path.c_str(), &doc), Status::Ok) << doc.why;
  ASSERT_EQ(load_stereo_calibration(path.c_str(), &cal), Status::Ok);
  EXPECT_EQ(cal.k1[0], 400.6);
  const std::string stamped = read_text(path);
  ASSERT_EQ(stamp_calibration_crc(path.c_str(), &doc), Status::Ok);
  EXPECT_EQ(read_text(path), stamped) << "stamping twice must give the same file";
  const std::string unstamped = good.substr(0, good.rfind('\n', good.size() - 2) + 1);
  EXPECT_EQ(read_calibration_yaml(write_file("calibration_crc.yaml", unstamped).c_str(), &doc), Status::BadData);
  EXPECT_NE(std::string(doc.why).find("the last line is not '# crc32:"), std::string::npos) << doc.why;
  std::string v2 = unstamped;
  const std::size_t version = v2.find("format_version: 1");
  ASSERT_NE(version, std::string::npos) << good;
  v2[version + 16] = '2';
  ASSERT_EQ(stamp_calibration_crc(write_file("calibration_crc.yaml", v2).c_str(), &doc), Status::Ok);
  EXPECT_EQ(read_calibration_yaml(path.c_str(), &doc), Status::VersionMismatch);
  EXPECT_STREQ(doc.why, "format_version 2, this software reads version 1");
  v2.erase(version, 18);
  ASSERT_EQ(stamp_calibration_crc(write_file("calibration_crc.yaml", v2).c_str(), &doc), Status::Ok);
  EXPECT_EQ(read_calibration_yaml(path.c_str(), &doc), Status::BadData);
  EXPECT_STREQ(doc.why, "no format_version");
  EXPECT_EQ(stamp_calibration_crc(write_file("calibration_crc.yaml", "%YAML:1.0\n---\na:\tb\n").c_str(), &doc),
            Status::BadData);
  EXPECT_EQ(read_text(path), "%YAML:1.0\n---\na:\tb\n") << "a refused stamp leaves the file as it was";
}

// Every prefix of a good file either parses or is refused; none reads past its end (ASan) or hangs.
TEST(CalibrationYaml, EveryPrefixOfAGoodFileParsesOrIsRefused) {
  const StereoCalibration c = test::example_calibration();
  const std::string path = ::testing::TempDir() + "/calibration_prefixes.yaml";
  ASSERT_EQ(save_stereo_calibration(path.c_str(), c), Status::Ok);
  CalYamlDoc whole;
  ASSERT_EQ(read_calibration_yaml(path.c_str(), &whole), Status::Ok) << whole.why;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  ASSERT_NE(f, nullptr);
  std::string text(4096, '\0');
  text.resize(std::fread(&text[0], 1, text.size(), f));
  ASSERT_EQ(std::fclose(f), 0);
  int accepted = 0;
  for (std::size_t n = 0; n <= text.size(); ++n) {
    std::vector<char> exact(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(n));  // no slack for ASan
    CalYamlDoc doc;
    const Status s = parse_calibration_yaml(n == 0 ? "" : exact.data(), exact.size(), &doc);
    ASSERT_TRUE(s == Status::Ok || s == Status::BadData) << n;
    if (s == Status::BadData) {
      EXPECT_NE(doc.why[0], '\0') << n;
    }
    accepted += s == Status::Ok ? 1 : 0;
  }
  EXPECT_GT(accepted, 0);
}

// The 64-byte file fuzz_calibration found, on which cv::FileStorage spins forever (a NUL byte in the
// line after "---"), and its minimised form: refused at once, naming the byte and its line.
TEST(StereoCalibrationFile, ACorruptFileThatHangsOpenCvIsRefusedWithItsLine) {
  const unsigned char found[] = {
      0x25, 0x59, 0x41, 0x4d, 0x4c, 0x3a, 0x31, 0x2e, 0x30, 0x0a, 0x2d, 0x2d, 0x2d, 0x2f, 0x66, 0x6f,
      0x72, 0x6d, 0x61, 0x74, 0x5f, 0x76, 0x65, 0x72, 0x73, 0x69, 0x6f, 0x6e, 0x3a, 0xd4, 0x00, 0x0a,
      0x69, 0x6d, 0x61, 0x67, 0x65, 0x5f, 0x77, 0x25, 0x59, 0x41, 0x4d, 0x4c, 0x3a, 0x31, 0x2e, 0x30,
      0x0a, 0x2d, 0x7e, 0x2d, 0x2d, 0x0a, 0x66, 0x6f, 0x72, 0x6d, 0x61, 0x74, 0x5f, 0x76, 0x69, 0x65};
  const std::string path = write_file("calibration_hangs_opencv.yaml", std::string(found, found + sizeof found));
  StereoCalibration cal;
  EXPECT_EQ(load_stereo_calibration(path.c_str(), &cal), Status::BadData);
  CalYamlDoc doc;
  EXPECT_EQ(read_calibration_yaml(path.c_str(), &doc), Status::BadData);
  EXPECT_STREQ(doc.why, "line 2: byte 0xd4 is not printable text");
  const std::string minimised("%YAML:1.\n---n\0\n:0\n-~--\n", 22);
  EXPECT_EQ(load_stereo_calibration(write_file("calibration_hangs_opencv_min.yaml", minimised).c_str(), &cal),
            Status::BadData);
  const std::string minimised_v10("%YAML:1.0\n---n\0\n:0\n-~--\n", 23);
  EXPECT_EQ(parse(minimised_v10, &doc), Status::BadData);
  EXPECT_STREQ(doc.why, "line 2: byte 0x00 is not printable text");
}

}  // namespace
}  // namespace slipnav
