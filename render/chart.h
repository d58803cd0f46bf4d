#pragma once

#include <string>
#include <vector>

#include "render/image.h"
#include "render/scene_view.h"

namespace uavrhc {

/// The paper's Figure 3: one bar per strategy (left axis, e.g. cost) and a line over the same
/// categories (right axis, e.g. mean solve time), with the values printed.
struct BarLineChartData {
  std::string title;
  std::vector<std::string> categories;  ///< x labels, e.g. "N = 5", "Adaptive", "Full"
  std::vector<double> bar_values;       ///< one per category, >= 0
  std::vector<double> line_values;      ///< one per category, >= 0 (empty: no line)
  std::string x_label = "Strategy";
  std::string bar_label = "Cost";
  std::string line_label = "Mean solve time [s]";
  std::string line_unit = " s";  ///< printed after each line value ("" for a ratio)
  Rgb bar_color{0.0f, 0.447f, 0.698f};
  Rgb line_color{0.835f, 0.369f, 0.0f};
};

/// Where render_bar_line_chart() puts things, for tests and annotation.
struct BarLineChartLayout {
  std::array<double, 4> plot_rect{};        ///< pixels, top-left origin: x0, y0, x1, y1
  std::vector<std::array<double, 4>> bars;  ///< each bar's pixel rectangle x0, y0, x1, y1
  double bar_axis_max = 0.0;                ///< value at the top of the plot, left axis
  double line_axis_max = 0.0;               ///< value at the top of the plot, right axis
};

/// Computes the layout of the chart for a width and height. @throws Error as the renderer.
BarLineChartLayout bar_line_chart_layout(const BarLineChartData& data, int width, int height);

/// Renders the chart. @throws Error when the value counts differ from the category count,
/// a value is negative or not finite, there are no categories, or the size is not positive.
Image render_bar_line_chart(const BarLineChartData& data, int width = 1600, int height = 1000);

/// One series of a grouped bar chart: one value per category.
struct BarSeries {
  std::string label;
  std::vector<double> values;  ///< >= 0; NaN: no value (drawn as a dash, never as a 0 bar)
};

/// Bars grouped by category, one bar per series in each group (e.g. reach rate per tile, one
/// bar per strategy), with the values printed above the bars.
struct GroupedBarChartData {
  std::string title;
  std::vector<std::string> categories;
  std::vector<BarSeries> series;
  std::string x_label;
  std::string y_label;
  int decimals = 2;  ///< of the printed values
};

/// Where render_grouped_bar_chart() puts its bars: bars[series][category], pixels x0, y0, x1,
/// y1 (top-left origin; a missing value's bar has zero height at the axis).
struct GroupedBarChartLayout {
  std::array<double, 4> plot_rect{};
  std::vector<std::vector<std::array<double, 4>>> bars;
  double axis_max = 0.0;
};

/// @throws Error when a series' value count differs from the category count, a value is
/// negative or infinite, there are no categories or series, or the size is not positive.
GroupedBarChartLayout grouped_bar_chart_layout(const GroupedBarChartData& data, int width,
                                               int height);
Image render_grouped_bar_chart(const GroupedBarChartData& data, int width = 1600,
                               int height = 1000);

/// One series of a line chart.
struct LineSeries {
  std::string label;
  std::vector<double> x;
  std::vector<double> y;
};

/// A line chart with markers (e.g. solve time against horizon N), several series.
struct LineChartData {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<LineSeries> series;
  bool log_y = false;  ///< logarithmic y axis (all y must then be > 0)
};

/// Renders a line chart. @throws Error when a series has x and y of different lengths, a value
/// is not finite, log_y has a non-positive y, there is no point, or the size is not positive.
Image render_line_chart(const LineChartData& data, int width = 1600, int height = 1000);

}  // namespace uavrhc
