#pragma once
// Reading and writing recorded streams (format: StreamFormat.hpp, docs/formats.md). Ground side /
// I/O thread: may allocate. The reader validates every file and reports each problem as a
// StreamFault naming the file and line; it keeps every line it safely can.
#include <cstdio>
#include <string>
#include <vector>

#include "components/interfaces/Image.hpp"
#include "platform/base/Status.hpp"
#include "platform/can/CanFrame.hpp"
#include "sim_io/stream/PngImage.hpp"
#include "sim_io/stream/StreamFormat.hpp"

namespace slipnav::stream {

struct StreamData {
  std::string dir;
  StreamMeta meta;
  StereoCalibration calibration;
  bool has_calibration = false;
  std::vector<CanFrame> can;          // in log order (non-decreasing stamps)
  std::vector<ImageEntry> images;     // strictly increasing stamps, files present
  std::vector<Pose3> poses;           // strictly increasing stamps
  std::vector<StreamFault> faults;
  bool usable = false;                // false when stream.yaml is missing/unreadable/wrong version
};

struct ReadOptions {
  bool check_image_files = true;   // stat() every referenced PNG (drop missing ones, with a fault)
  bool decode_images = false;      // decode every PNG at read time (slow; player decodes lazily)
};

// Reads a whole stream directory. Returns data.usable.
bool read_stream(const std::string& dir, StreamData& data, const ReadOptions& options = {});

// Individual files (each appends faults with its file name; line numbers are 1-based).
bool read_stream_yaml(const std::string& path, StreamMeta& meta, std::vector<StreamFault>& faults);
bool read_calibration(const std::string& path, StereoCalibration& calib, std::vector<StreamFault>& faults);
void read_can_log(const std::string& path, std::vector<CanFrame>& frames, std::vector<StreamFault>& faults);
void read_images_csv(const std::string& dir, std::vector<ImageEntry>& images, std::vector<StreamFault>& faults,
                     bool check_files);
void read_pose_tum(const std::string& path, std::vector<Pose3>& poses, std::vector<StreamFault>& faults);

bool write_stream_yaml(const std::string& path, const StreamMeta& meta);
bool write_calibration(const std::string& path, const StereoCalibration& calib);
// One TUM line: "sec.nanosec tx ty tz qx qy qz qw".
std::string format_tum_line(const Pose3& pose);

// PoseWriter: pose.txt (TUM, one line a pose, flushed) with its header naming the source.
class PoseWriter {
 public:
  PoseWriter() = default;
  ~PoseWriter() { (void)close(); }
  PoseWriter(const PoseWriter&) = delete;
  PoseWriter& operator=(const PoseWriter&) = delete;
  bool open(const std::string& path, const std::string& pose_source);
  bool write(const Pose3& pose);
  // False when a write or the close failed.
  bool close();
  bool is_open() const { return file_ != nullptr; }
  std::size_t written() const { return written_; }

 private:
  std::FILE* file_ = nullptr;
  std::size_t written_ = 0;
  bool ok_ = true;
};

// StreamRecorder: writes the format incrementally (used by the simulator and by the onboard run
// mode's recording thread). Frames and poses must be recorded in time order per file.
class StreamRecorder {
 public:
  StreamRecorder() = default;
  ~StreamRecorder() { (void)close(); }
  StreamRecorder(const StreamRecorder&) = delete;
  StreamRecorder& operator=(const StreamRecorder&) = delete;

  // Creates dir (and images/left, images/right), writes stream.yaml and calibration.yaml.
  bool open(const std::string& dir, const StreamMeta& meta, const StereoCalibration& calib, std::string* error);
  // Before open(): can.log is written by someone else (e.g. a CanLogRecorder on the flight thread);
  // record_can() is then refused.
  void set_external_can_log(bool external) { external_can_log_ = external; }
  // Before open(): pose.txt is written by someone else (e.g. the onboard run from its VO's poses, on
  // its flight thread); record_pose() is then refused.
  void set_external_pose_file(bool external) { external_pose_file_ = external; }
  bool record_can(const CanFrame& frame);
  // Images and poses reach the file line by line (flushed), CAN lines through stdio's buffer.
  bool record_images(std::int64_t stamp_ns, const ConstImageU8& left, const ConstImageU8& right);
  bool record_pose(const Pose3& pose);
  // Flushes and rewrites stream.yaml with the final duration. Idempotent.
  bool close();
  const std::string& dir() const { return dir_; }
  StreamMeta& meta() { return meta_; }
  std::size_t images_written() const { return image_count_; }
  std::size_t can_frames_written() const { return can_count_; }
  void set_png_compression(int level) { png_compression_ = level; }

 private:
  std::string dir_;
  StreamMeta meta_;
  std::FILE* can_ = nullptr;
  std::FILE* images_ = nullptr;
  PoseWriter pose_;
  std::size_t image_count_ = 0;
  std::size_t can_count_ = 0;
  std::int64_t last_stamp_ns_ = 0;
  bool ok_ = true;
  bool open_ = false;
  int png_compression_ = 3;
  bool external_can_log_ = false;
  bool external_pose_file_ = false;
};

}  // namespace slipnav::stream
