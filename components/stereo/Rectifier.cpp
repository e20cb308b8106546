// Rectifier: fixed-point maps built at init, our own bilinear remap per frame. See Rectifier.hpp.
#include "components/stereo/Rectifier.hpp"

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>

namespace slipnav {

Status Rectifier::init(InitArena& arena, const StereoCalibration& cal, double alpha) {
  if (initialized()) return Status::AlreadyInitialized;
  if (!cal.valid() || cal.image_width > 32767 || cal.image_height > 32767 || alpha < -1.0 || alpha > 1.0) {
    return Status::InvalidArgument;
  }
  // OpenCV would start its worker pool for these calls; keep them on this thread so no idle
  // workers are left spinning beside the flight thread (and timing stays repeatable).
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  struct Restore {
    int n;
    ~Restore() { cv::setNumThreads(n); }
  } restore{threads};
  try {
    const cv::Size size(cal.image_width, cal.image_height);
    const cv::Mat k1(3, 3, CV_64F, const_cast<double*>(cal.k1)), k2(3, 3, CV_64F, const_cast<double*>(cal.k2));
    const cv::Mat d1(1, 8, CV_64F, const_cast<double*>(cal.d1)), d2(1, 8, CV_64F, const_cast<double*>(cal.d2));
    const cv::Mat r(3, 3, CV_64F, const_cast<double*>(cal.r)), t(3, 1, CV_64F, const_cast<double*>(cal.t));
    cv::Mat r1, r2, p1, p2, q;
    cv::stereoRectify(k1, d1, k2, d2, size, r, t, r1, r2, p1, p2, q, cv::CALIB_ZERO_DISPARITY, alpha, size);
    cv::Mat mx[2], my[2];
    cv::initUndistortRectifyMap(k1, d1, r1, p1, size, CV_32FC1, mx[0], my[0]);
    cv::initUndistortRectifyMap(k2, d2, r2, p2, size, CV_32FC1, mx[1], my[1]);
    const float* map_x[2] = {mx[0].ptr<float>(0), mx[1].ptr<float>(0)};
    const float* map_y[2] = {my[0].ptr<float>(0), my[1].ptr<float>(0)};
    src_w_ = out_w_ = size.width;
    src_h_ = out_h_ = size.height;
    const Status s = store_maps(arena, map_x, map_y);
    if (!ok(s)) return s;
    camera_.fx = p1.at<double>(0, 0);
    camera_.fy = p1.at<double>(1, 1);
    camera_.cx = p1.at<double>(0, 2);
    camera_.cy = p1.at<double>(1, 2);
    camera_.width = size.width;
    camera_.height = size.height;
    baseline_m_ = -p2.at<double>(0, 3) / p2.at<double>(0, 0);  // P2(0,3) = -fx * baseline
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r1_(i, j) = r1.at<double>(i, j);
  } catch (const cv::Exception&) {
    maps_[0] = maps_[1] = nullptr;
    return Status::InvalidArgument;
  }
  return Status::Ok;
}

Status Rectifier::init_from_maps(InitArena& arena, std::int32_t src_w, std::int32_t src_h, std::int32_t out_w,
                                 std::int32_t out_h, const float* map_x[2], const float* map_y[2]) {
  if (initialized()) return Status::AlreadyInitialized;
  if (src_w < 2 || src_h < 2 || out_w < 1 || out_h < 1 || src_w > 32767 || src_h > 32767 || map_x == nullptr ||
      map_y == nullptr) {
    return Status::InvalidArgument;
  }
  src_w_ = src_w;
  src_h_ = src_h;
  out_w_ = out_w;
  out_h_ = out_h;
  camera_.width = out_w;
  camera_.height = out_h;
  return store_maps(arena, map_x, map_y);
}

Status Rectifier::store_maps(InitArena& arena, const float* map_x[2], const float* map_y[2]) {
  const std::size_t n = static_cast<std::size_t>(out_w_) * static_cast<std::size_t>(out_h_);
  Entry* m[2] = {arena.take<Entry>(n), arena.take<Entry>(n)};
  if (m[0] == nullptr || m[1] == nullptr) return Status::CapacityExceeded;
  for (int c = 0; c < 2; ++c) {
    if (map_x[c] == nullptr || map_y[c] == nullptr) return Status::InvalidArgument;
    for (std::size_t i = 0; i < n; ++i) {
      Entry& e = m[c][i];
      const float fx = map_x[c][i], fy = map_y[c][i];
      // OpenCV's conversion: round(coordinate * 32), integer part >> 5, fraction & 31.
      if (!std::isfinite(fx) || !std::isfinite(fy) || std::fabs(fx) > 30000.0f || std::fabs(fy) > 30000.0f) {
        e.x = -2;
        e.y = -2;
        e.inside = 0;
        continue;
      }
      const int ix = static_cast<int>(std::lrint(fx * 32.0f)), iy = static_cast<int>(std::lrint(fy * 32.0f));
      e.x = static_cast<std::int16_t>(ix >> 5);
      e.y = static_cast<std::int16_t>(iy >> 5);
      e.fx = static_cast<std::uint8_t>(ix & 31);
      e.fy = static_cast<std::uint8_t>(iy & 31);
      e.inside = static_cast<std::uint8_t>(e.x >= 0 && e.y >= 0 && e.x + 1 < src_w_ && e.y + 1 < src_h_);
    }
  }
  maps_[0] = m[0];
  maps_[1] = m[1];
  return Status::Ok;
}

Status Rectifier::rectify_rows(int which, ConstImageU8 raw, ImageU8 out, std::int32_t row_begin, std::int32_t row_end) {
  if (!initialized() || (which != 0 && which != 1) || !raw.valid() || !out.valid() || raw.channels != 1 ||
      out.channels != 1 || raw.width != src_w_ || raw.height != src_h_ || out.width != out_w_ ||
      out.height != out_h_ || row_begin < 0 || row_end > out_h_ || row_begin > row_end) {
    ++rejected_;
    return Status::InvalidArgument;
  }
  const Entry* map = maps_[which];
  const std::int32_t stride = raw.stride;
  for (std::int32_t y = row_begin; y < row_end; ++y) {
    const Entry* e = map + static_cast<std::ptrdiff_t>(y) * out_w_;
    std::uint8_t* o = out.row(y);
    for (std::int32_t x = 0; x < out_w_; ++x) {
      const Entry& m = e[x];
      const int wx1 = m.fx, wx0 = 32 - m.fx, wy1 = m.fy, wy0 = 32 - m.fy;
      int p00, p01, p10, p11;
      if (m.inside) {
        const std::uint8_t* p = raw.data + static_cast<std::ptrdiff_t>(m.y) * stride + m.x;
        p00 = p[0];
        p01 = p[1];
        p10 = p[stride];
        p11 = p[stride + 1];
      } else {
        // Taps outside the image read as 0 (BORDER_CONSTANT).
        auto tap = [&](int xx, int yy) -> int {
          return (xx >= 0 && yy >= 0 && xx < src_w_ && yy < src_h_) ? raw.data[static_cast<std::ptrdiff_t>(yy) * stride + xx]
                                                                     : 0;
        };
        p00 = tap(m.x, m.y);
        p01 = tap(m.x + 1, m.y);
        p10 = tap(m.x, m.y + 1);
        p11 = tap(m.x + 1, m.y + 1);
      }
      const int v = (p00 * wx0 + p01 * wx1) * wy0 + (p10 * wx0 + p11 * wx1) * wy1;
      o[x] = static_cast<std::uint8_t>((v + 512) >> 10);
    }
  }
  return Status::Ok;
}

}  // namespace slipnav
