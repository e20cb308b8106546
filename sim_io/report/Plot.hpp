#pragma once
// Plot: small chart renderer over OpenCV drawing for the ground reports (slip_vs_truth.png,
// error_by_range.png, learned slip curves, confusion matrices). Axes with ticks and numbers, axis
// labels with units, a title, a legend; line, scatter, band and bar series. Ground code only.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace slipnav::report {

struct Series {
  enum class Kind { Line, Scatter, Bars };
  Kind kind = Kind::Line;
  std::string label;
  std::vector<double> x;
  std::vector<double> y;
  std::vector<double> y_err;  // optional ± band (Line) or error bars (Bars)
  cv::Scalar colour{40, 40, 200};
  int thickness = 2;
};

struct PlotSpec {
  std::string title;
  std::string x_label;
  std::string y_label;
  int width = 900;
  int height = 520;
  bool fixed_x = false, fixed_y = false;
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;
  std::vector<std::string> x_category_names;  // for bar charts: names under each integer x
  std::vector<double> h_lines;                // horizontal reference lines (dashed)
};

// Renders the series into an image (white background).
cv::Mat render_plot(const PlotSpec& spec, const std::vector<Series>& series);
bool write_plot(const std::string& path, const PlotSpec& spec, const std::vector<Series>& series);

// A colour for series i of a fixed palette (distinct, colour-blind friendly).
cv::Scalar palette(int i);

// Draws a horizontal colour bar with labelled ends into img at rect, for a value range and colormap.
void draw_colorbar(cv::Mat& img, const cv::Rect& rect, double v_min, double v_max, int colormap,
                   const std::string& label);

}  // namespace slipnav::report
