#include "render/chart.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "render_test_util.h"
#include "world/error.h"

using uavrhc::BarLineChartData;
using uavrhc::Image;
using uavrhc::test::colour_distance;

namespace {

BarLineChartData figure_three() {
  BarLineChartData data;
  data.title = "Cost and solve time per strategy";
  data.categories = {"N = 5", "N = 8", "N = 10", "Adaptive", "Full"};
  data.bar_values = {412.0, 377.5, 360.0, 356.2, 352.9};
  data.line_values = {0.013, 0.17, 0.23, 0.09, 1.12};
  return data;
}

}  // namespace

TEST_CASE("bar/line chart: size, bar positions and colours", "[render][chart]") {
  const BarLineChartData data = figure_three();
  const auto layout = uavrhc::bar_line_chart_layout(data, 1000, 700);
  const Image image = uavrhc::render_bar_line_chart(data, 1000, 700);
  REQUIRE(image.width == 1000);
  REQUIRE(image.height == 700);
  REQUIRE(layout.bars.size() == 5);
  const auto& plot = layout.plot_rect;
  CHECK(layout.bar_axis_max >= 412.0);
  CHECK(layout.line_axis_max >= 1.12);
  for (std::size_t i = 0; i < layout.bars.size(); ++i) {
    const auto& b = layout.bars[i];
    // Heights proportional to the values on an axis from 0 (at the plot's bottom).
    CHECK((b[3] - b[1]) / (plot[3] - plot[1]) == Approx(data.bar_values[i] / layout.bar_axis_max));
    CHECK(b[3] == Approx(plot[3]));
    // Bars in category order, left to right, not overlapping.
    if (i > 0) CHECK(b[0] > layout.bars[i - 1][2]);
    // A pixel in the lower part of the bar (below the line's points) has the bar colour.
    const Eigen::Vector2d inside{0.5 * (b[0] + b[2]) - 0.15 * (b[2] - b[0]), b[3] - 6.0};
    CHECK(colour_distance(image, inside, data.bar_color) <= 4);
  }
  // Between two bars, just above the bottom axis: background.
  const double gap_x = 0.5 * (layout.bars[0][2] + layout.bars[1][0]);
  CHECK(colour_distance(image, {gap_x, plot[3] - 4.0}, {1.0f, 1.0f, 1.0f}) == 0);
}

TEST_CASE("charts are deterministic and check their input", "[render][chart]") {
  const BarLineChartData data = figure_three();
  CHECK(uavrhc::encode_png(uavrhc::render_bar_line_chart(data, 600, 400)) ==
        uavrhc::encode_png(uavrhc::render_bar_line_chart(data, 600, 400)));
  BarLineChartData bad = data;
  bad.bar_values.pop_back();
  REQUIRE_THROWS_WITH(uavrhc::render_bar_line_chart(bad), Catch::Contains("one per category"));
  bad = data;
  bad.line_values[2] = -1.0;
  REQUIRE_THROWS_WITH(uavrhc::render_bar_line_chart(bad), Catch::Contains("line_values[2]"));
  bad = data;
  bad.categories.clear();
  bad.bar_values.clear();
  bad.line_values.clear();
  REQUIRE_THROWS_WITH(uavrhc::render_bar_line_chart(bad), Catch::Contains("no categories"));
  REQUIRE_THROWS_WITH(uavrhc::render_bar_line_chart(data, 80, 60),
                      Catch::Contains("leaves no room"));
  REQUIRE_THROWS_WITH(uavrhc::render_bar_line_chart(data, 0, 10),
                      Catch::Contains("expected positive"));
}

TEST_CASE("line chart: size and input checks", "[render][chart]") {
  uavrhc::LineChartData data;
  data.title = "Solve time against horizon";
  data.x_label = "Horizon N";
  data.y_label = "Mean solve time [s]";
  data.log_y = true;
  data.series.push_back({"Optimised", {5, 8, 10, 14, 19}, {0.011, 0.083, 0.13, 0.32, 0.42}});
  data.series.push_back({"Baseline", {5, 8, 10, 14, 19}, {0.013, 0.17, 0.24, 1.45, 0.79}});
  const Image image = uavrhc::render_line_chart(data, 900, 600);
  CHECK(image.width == 900);
  CHECK(image.height == 600);
  auto bad = data;
  bad.series[1].y[0] = 0.0;
  REQUIRE_THROWS_WITH(uavrhc::render_line_chart(bad), Catch::Contains("y > 0"));
  bad = data;
  bad.series[0].x.pop_back();
  REQUIRE_THROWS_WITH(uavrhc::render_line_chart(bad), Catch::Contains("equal"));
}

TEST_CASE("grouped bar chart: bars per series, heights, colours, missing values",
          "[render][chart]") {
  uavrhc::GroupedBarChartData data;
  data.title = "Reach per tile";
  data.categories = {"denhaag (bbox)", "delft (footprint)", "grid1"};
  data.series = {{"fixed8", {100.0, 90.0, 50.0}},
                 {"adaptive", {95.0, std::numeric_limits<double>::quiet_NaN(), 25.0}}};
  data.y_label = "reached %";
  const auto layout = uavrhc::grouped_bar_chart_layout(data, 1200, 700);
  const Image image = uavrhc::render_grouped_bar_chart(data, 1200, 700);
  REQUIRE(image.width == 1200);
  REQUIRE(layout.bars.size() == 2);
  const auto& plot = layout.plot_rect;
  CHECK(layout.axis_max >= 100.0);
  for (std::size_t s = 0; s < 2; ++s) {
    REQUIRE(layout.bars[s].size() == 3);
    for (std::size_t i = 0; i < 3; ++i) {
      const auto& b = layout.bars[s][i];
      const double v = data.series[s].values[i];
      CHECK(b[3] == Approx(plot[3]));
      if (std::isnan(v)) {
        CHECK(b[1] == Approx(plot[3]));  // no bar: never drawn as a 0 that reads as a value
        continue;
      }
      CHECK((b[3] - b[1]) / (plot[3] - plot[1]) == Approx(v / layout.axis_max));
      // The bar has its series' colour (the path palette, in series order).
      const Eigen::Vector2d inside{0.5 * (b[0] + b[2]), b[3] - 6.0};
      CHECK(colour_distance(image, inside, uavrhc::path_palette(static_cast<int>(s))) <= 4);
    }
  }
  // In each group the series' bars stand side by side, and groups do not overlap.
  CHECK(layout.bars[1][0][0] >= layout.bars[0][0][2] - 1e-9);
  CHECK(layout.bars[0][1][0] > layout.bars[1][0][2]);
  // Where the missing bar would stand (above its dash): background.
  const auto& gap = layout.bars[1][1];
  const double up = plot[3] - 0.3 * (plot[3] - plot[1]);
  CHECK(colour_distance(image, {0.5 * (gap[0] + gap[2]), up}, {1.0f, 1.0f, 1.0f}) == 0);
  // And a real bar at that height is coloured (the check above can fail).
  const auto& real = layout.bars[0][1];
  CHECK(colour_distance(image, {0.5 * (real[0] + real[2]), up}, uavrhc::path_palette(0)) <= 4);
  uavrhc::GroupedBarChartData bad = data;
  bad.series[0].values.pop_back();
  REQUIRE_THROWS_WITH(uavrhc::render_grouped_bar_chart(bad),
                      Catch::Contains("series \"fixed8\" has 2 values"));
  bad = data;
  bad.series[1].values[0] = -1.0;
  REQUIRE_THROWS_WITH(uavrhc::render_grouped_bar_chart(bad), Catch::Contains("value 0 = -1"));
  bad.series.clear();
  REQUIRE_THROWS_WITH(uavrhc::render_grouped_bar_chart(bad), Catch::Contains("no series"));
}
