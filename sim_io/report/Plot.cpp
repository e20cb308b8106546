#include "sim_io/report/Plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace slipnav::report {

namespace {

double nice_step(double range, int target_ticks) {
  const double raw = range / std::max(1, target_ticks);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double n = raw / mag;
  const double nice = n < 1.5 ? 1 : n < 3 ? 2 : n < 7 ? 5 : 10;
  return nice * mag;
}

std::string fmt(double v) {
  char buf[32];
  if (std::fabs(v) >= 1000 || (std::fabs(v) < 0.01 && v != 0)) {
    std::snprintf(buf, sizeof(buf), "%.2g", v);
  } else {
    std::snprintf(buf, sizeof(buf), "%.4g", v);
  }
  return buf;
}

void put_text(cv::Mat& img, const std::string& s, cv::Point p, double scale, const cv::Scalar& c, int thick = 1) {
  cv::putText(img, s, p, cv::FONT_HERSHEY_SIMPLEX, scale, c, thick, cv::LINE_AA);
}

cv::Size text_size(const std::string& s, double scale, int thick = 1) {
  int base = 0;
  return cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, scale, thick, &base);
}

}  // namespace

cv::Scalar palette(int i) {
  static const cv::Scalar kColours[] = {
      {178, 114, 0}, {0, 94, 213}, {115, 158, 0}, {167, 121, 204}, {233, 180, 86}, {66, 228, 240}, {0, 0, 0}, {90, 90, 90}};
  return kColours[static_cast<std::size_t>(i) % (sizeof(kColours) / sizeof(kColours[0]))];
}

cv::Mat render_plot(const PlotSpec& spec, const std::vector<Series>& series) {
  cv::Mat img(spec.height, spec.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 80, right = 20, top = 50, bottom = 70;
  const cv::Rect area(left, top, spec.width - left - right, spec.height - top - bottom);

  double x0 = spec.x_min, x1 = spec.x_max, y0 = spec.y_min, y1 = spec.y_max;
  if (!spec.fixed_x || !spec.fixed_y) {
    double ax0 = 1e300, ax1 = -1e300, ay0 = 1e300, ay1 = -1e300;
    for (const Series& s : series) {
      for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
        const double e = i < s.y_err.size() && std::isfinite(s.y_err[i]) ? s.y_err[i] : 0.0;
        ax0 = std::min(ax0, s.x[i]);
        ax1 = std::max(ax1, s.x[i]);
        ay0 = std::min(ay0, s.y[i] - e);
        ay1 = std::max(ay1, s.y[i] + e);
      }
      if (s.kind == Series::Kind::Bars) ay0 = std::min(ay0, 0.0);
    }
    for (double h : spec.h_lines) {
      ay0 = std::min(ay0, h);
      ay1 = std::max(ay1, h);
    }
    if (ax0 > ax1) ax0 = 0, ax1 = 1;
    if (ay0 > ay1) ay0 = 0, ay1 = 1;
    if (ax1 - ax0 < 1e-12) ax0 -= 0.5, ax1 += 0.5;
    if (ay1 - ay0 < 1e-12) ay0 -= 0.5, ay1 += 0.5;
    const double py = 0.05 * (ay1 - ay0);
    if (!spec.fixed_x) {
      x0 = ax0;
      x1 = ax1;
      bool bars = false;
      for (const Series& s : series) bars = bars || s.kind == Series::Kind::Bars;
      if (bars) x0 -= 0.6, x1 += 0.6;
    }
    if (!spec.fixed_y) y0 = ay0 - py, y1 = ay1 + py;
  }
  auto X = [&](double v) { return area.x + static_cast<int>(std::lround((v - x0) / (x1 - x0) * area.width)); };
  auto Y = [&](double v) { return area.y + area.height - static_cast<int>(std::lround((v - y0) / (y1 - y0) * area.height)); };

  // Grid, ticks and numbers.
  const cv::Scalar grid(225, 225, 225), ink(30, 30, 30);
  const double ys = nice_step(y1 - y0, 6);
  for (double v = std::ceil(y0 / ys) * ys; v <= y1 + 1e-9; v += ys) {
    cv::line(img, {area.x, Y(v)}, {area.x + area.width, Y(v)}, grid, 1);
    const std::string t = fmt(std::fabs(v) < ys * 1e-6 ? 0.0 : v);
    put_text(img, t, {area.x - 8 - text_size(t, 0.45).width, Y(v) + 5}, 0.45, ink);
  }
  if (!spec.x_category_names.empty()) {
    for (std::size_t i = 0; i < spec.x_category_names.size(); ++i) {
      const std::string& t = spec.x_category_names[i];
      put_text(img, t, {X(static_cast<double>(i)) - text_size(t, 0.45).width / 2, area.y + area.height + 20}, 0.45, ink);
    }
  } else {
    const double xs = nice_step(x1 - x0, 8);
    for (double v = std::ceil(x0 / xs) * xs; v <= x1 + 1e-9; v += xs) {
      cv::line(img, {X(v), area.y}, {X(v), area.y + area.height}, grid, 1);
      const std::string t = fmt(std::fabs(v) < xs * 1e-6 ? 0.0 : v);
      put_text(img, t, {X(v) - text_size(t, 0.45).width / 2, area.y + area.height + 20}, 0.45, ink);
    }
  }
  cv::rectangle(img, area, ink, 1);
  if (y0 < 0 && y1 > 0) cv::line(img, {area.x, Y(0)}, {area.x + area.width, Y(0)}, cv::Scalar(150, 150, 150), 1);
  for (double h : spec.h_lines) {
    for (int x = area.x; x < area.x + area.width; x += 12) {
      cv::line(img, {x, Y(h)}, {std::min(x + 6, area.x + area.width), Y(h)}, cv::Scalar(60, 60, 200), 1);
    }
  }

  // Series, clipped to the plot area.
  cv::Mat roi = img(area);
  const cv::Point off(-area.x, -area.y);
  int bar_series = 0, bar_index = 0;
  for (const Series& s : series) bar_series += s.kind == Series::Kind::Bars ? 1 : 0;
  for (const Series& s : series) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    if (s.kind == Series::Kind::Line) {
      if (!s.y_err.empty()) {
        for (std::size_t i = 1; i < n; ++i) {
          if (i >= s.y_err.size()) break;
          std::vector<cv::Point> quad = {cv::Point(X(s.x[i - 1]), Y(s.y[i - 1] + s.y_err[i - 1])) + off,
                                         cv::Point(X(s.x[i]), Y(s.y[i] + s.y_err[i])) + off,
                                         cv::Point(X(s.x[i]), Y(s.y[i] - s.y_err[i])) + off,
                                         cv::Point(X(s.x[i - 1]), Y(s.y[i - 1] - s.y_err[i - 1])) + off};
          const cv::Scalar light = 0.25 * s.colour + 0.75 * cv::Scalar(255, 255, 255);
          cv::fillConvexPoly(roi, quad, light, cv::LINE_AA);
        }
      }
      for (std::size_t i = 1; i < n; ++i) {
        if (!std::isfinite(s.y[i]) || !std::isfinite(s.y[i - 1])) continue;
        cv::line(roi, cv::Point(X(s.x[i - 1]), Y(s.y[i - 1])) + off, cv::Point(X(s.x[i]), Y(s.y[i])) + off, s.colour,
                 s.thickness, cv::LINE_AA);
      }
    } else if (s.kind == Series::Kind::Scatter) {
      for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(s.y[i])) continue;
        cv::circle(roi, cv::Point(X(s.x[i]), Y(s.y[i])) + off, 2 + s.thickness / 2, s.colour, cv::FILLED, cv::LINE_AA);
      }
    } else {
      const double slot = 0.8 / std::max(1, bar_series);
      for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(s.y[i])) continue;
        const double xc = s.x[i] - 0.4 + slot * (bar_index + 0.5);
        const cv::Point a(X(xc - slot * 0.45), Y(s.y[i]));
        const cv::Point b(X(xc + slot * 0.45), Y(std::max(y0, 0.0)));
        cv::rectangle(roi, a + off, b + off, s.colour, cv::FILLED);
        if (i < s.y_err.size() && std::isfinite(s.y_err[i])) {
          cv::line(roi, cv::Point(X(xc), Y(s.y[i] - s.y_err[i])) + off, cv::Point(X(xc), Y(s.y[i] + s.y_err[i])) + off,
                   ink, 1);
        }
        const std::string t = fmt(s.y[i]);
        put_text(img, t, {X(xc) - text_size(t, 0.4).width / 2, std::max(area.y + 12, Y(s.y[i]) - 4)}, 0.4, ink);
      }
      ++bar_index;
    }
  }

  // Title, labels, legend.
  put_text(img, spec.title, {area.x, 30}, 0.65, ink, 2);
  put_text(img, spec.x_label, {area.x + area.width / 2 - text_size(spec.x_label, 0.5).width / 2, spec.height - 20},
           0.5, ink);
  {
    const cv::Size ts = text_size(spec.y_label, 0.5);
    cv::Mat label(ts.height + 10, ts.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
    put_text(label, spec.y_label, {2, ts.height + 2}, 0.5, ink);
    cv::Mat rotated;
    cv::rotate(label, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int yy = std::max(0, area.y + area.height / 2 - rotated.rows / 2);
    if (yy + rotated.rows <= img.rows && rotated.cols + 4 <= img.cols) rotated.copyTo(img(cv::Rect(4, yy, rotated.cols, rotated.rows)));
  }
  int ly = area.y + 16;
  for (const Series& s : series) {
    if (s.label.empty()) continue;
    const int lx = area.x + area.width - 10 - text_size(s.label, 0.45).width - 30;
    cv::rectangle(img, {lx - 4, ly - 12}, {area.x + area.width - 6, ly + 6}, cv::Scalar(255, 255, 255), cv::FILLED);
    cv::line(img, {lx, ly - 3}, {lx + 22, ly - 3}, s.colour, 3);
    put_text(img, s.label, {lx + 28, ly + 2}, 0.45, ink);
    ly += 20;
  }
  return img;
}

bool write_plot(const std::string& path, const PlotSpec& spec, const std::vector<Series>& series) {
  try {
    return cv::imwrite(path, render_plot(spec, series));
  } catch (const cv::Exception&) {
    return false;
  }
}

void draw_colorbar(cv::Mat& img, const cv::Rect& rect, double v_min, double v_max, int colormap,
                   const std::string& label) {
  cv::Mat ramp(1, 256, CV_8UC1);
  for (int i = 0; i < 256; ++i) ramp.at<unsigned char>(0, i) = static_cast<unsigned char>(i);
  cv::Mat coloured;
  cv::applyColorMap(ramp, coloured, colormap);
  cv::Mat scaled;
  cv::resize(coloured, scaled, rect.size(), 0, 0, cv::INTER_LINEAR);
  scaled.copyTo(img(rect));
  const cv::Scalar ink(30, 30, 30);
  cv::rectangle(img, rect, ink, 1);
  put_text(img, fmt(v_min), {rect.x, rect.y + rect.height + 16}, 0.45, ink);
  const std::string hi = fmt(v_max);
  put_text(img, hi, {rect.x + rect.width - text_size(hi, 0.45).width, rect.y + rect.height + 16}, 0.45, ink);
  put_text(img, label, {rect.x + rect.width / 2 - text_size(label, 0.45).width / 2, rect.y - 6}, 0.45, ink);
}

}  // namespace slipnav::report
