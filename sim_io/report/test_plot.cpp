#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "sim_io/report/Plot.hpp"

namespace slipnav::report {

TEST(Plot, DrawsSeriesInsideAxesWithLegend) {
  Series line;
  line.label = "predicted";
  line.colour = cv::Scalar(255, 0, 0);  // pure blue (BGR) to find it in the image
  for (int i = 0; i <= 10; ++i) {
    line.x.push_back(i);
    line.y.push_back(i * i);
  }
  PlotSpec spec;
  spec.title = "test";
  spec.x_label = "x (m)";
  spec.y_label = "slip (%)";
  const cv::Mat img = render_plot(spec, {line});
  ASSERT_EQ(img.cols, spec.width);
  ASSERT_EQ(img.rows, spec.height);
  // The curve rises: blue pixels near the bottom-left and the top-right of the plot area.
  auto blue_in = [&](cv::Rect r) {
    cv::Mat mask;
    cv::inRange(img(r), cv::Scalar(200, 0, 0), cv::Scalar(255, 80, 80), mask);
    return cv::countNonZero(mask);
  };
  EXPECT_GT(blue_in(cv::Rect(80, 380, 150, 70)), 5);
  EXPECT_GT(blue_in(cv::Rect(700, 50, 180, 120)), 5);
  EXPECT_EQ(blue_in(cv::Rect(700, 350, 150, 80)), 0);  // nothing bottom-right
}

TEST(Plot, BarsAndEmptySeriesDoNotCrash) {
  Series bars;
  bars.kind = Series::Kind::Bars;
  bars.x = {0, 1, 2};
  bars.y = {3.5, std::nan(""), 7.0};
  PlotSpec spec;
  spec.x_category_names = {"<2 m", "2-3 m", "3-4 m"};
  EXPECT_FALSE(render_plot(spec, {bars}).empty());
  EXPECT_FALSE(render_plot(spec, {}).empty());
}

}  // namespace slipnav::report
