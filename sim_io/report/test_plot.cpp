#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <utility>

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

// Bars are drawn where the data says: one bar per finite value (none for NaN), heights in
// proportion to the values on a fixed axis from 0, in x order.
TEST(Plot, BarsHeightsFollowTheValues) {
  Series bars;
  bars.kind = Series::Kind::Bars;
  bars.colour = cv::Scalar(0, 255, 0);  // pure green, nowhere else in the chart (no label: no legend)
  bars.x = {0, 1, 2};
  bars.y = {3.5, std::nan(""), 7.0};
  PlotSpec spec;
  spec.x_category_names = {"<2 m", "2-3 m", "3-4 m"};
  spec.fixed_y = true;
  spec.y_min = 0.0;
  spec.y_max = 10.0;
  const cv::Mat img = render_plot(spec, {bars});
  cv::Mat mask, labels, stats, centroids;
  cv::inRange(img, cv::Scalar(0, 230, 0), cv::Scalar(40, 255, 40), mask);
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids) - 1;  // minus background
  ASSERT_EQ(n, 2) << "green regions drawn";
  int first = 1, second = 2;
  if (stats.at<int>(first, cv::CC_STAT_LEFT) > stats.at<int>(second, cv::CC_STAT_LEFT)) std::swap(first, second);
  const int h1 = stats.at<int>(first, cv::CC_STAT_HEIGHT), h2 = stats.at<int>(second, cv::CC_STAT_HEIGHT);
  EXPECT_GT(h1, 20);
  EXPECT_NEAR(static_cast<double>(h2) / h1, 2.0, 0.1) << "bar heights " << h1 << " and " << h2 << " px";
  // Both bars stand on the same baseline (y = 0).
  EXPECT_NEAR(stats.at<int>(first, cv::CC_STAT_TOP) + h1, stats.at<int>(second, cv::CC_STAT_TOP) + h2, 2);
  // The NaN slot between them is empty: the gap is wider than a bar.
  const int gap = stats.at<int>(second, cv::CC_STAT_LEFT) -
                  (stats.at<int>(first, cv::CC_STAT_LEFT) + stats.at<int>(first, cv::CC_STAT_WIDTH));
  EXPECT_GT(gap, stats.at<int>(first, cv::CC_STAT_WIDTH));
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
