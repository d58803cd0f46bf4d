#include "render/chart.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "render/internal/axes.h"
#include "render/internal/canvas.h"
#include "render/offscreen_context.h"
#include "world/error.h"

namespace uavrhc {

using render_detail::Canvas;
using render_detail::grey;
using render_detail::HAlign;
using render_detail::rgba;
using render_detail::Rgba;
using render_detail::text_height;
using render_detail::text_width;
using render_detail::VAlign;

namespace {

double unit_scale(int width, int height) {
  return std::max(1.0, std::min(width * 0.75, static_cast<double>(height)) / 400.0);
}

void check_size(const char* what, int width, int height) {
  if (width <= 0 || height <= 0) {
    throw Error(
        fmt::format("{}: size {}x{}: expected positive width and height", what, width, height));
  }
}

void check_values(const char* what, const char* field, const std::vector<double>& values,
                  std::size_t expected, bool non_negative) {
  if (values.size() != expected) {
    throw Error(fmt::format("{}: {} has {} values: expected one per category ({})", what, field,
                            values.size(), expected));
  }
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i]) || (non_negative && values[i] < 0.0)) {
      throw Error(
          fmt::format("{}: {}[{}] = {}: expected a finite value >= 0", what, field, i, values[i]));
    }
  }
}

struct Frame {
  double u = 1.0;
  double title_y = 0.0;
  double legend_y = 0.0;
  double legend_row_h = 0.0;  ///< between the centres of two legend rows
  std::array<double, 4> plot{};
};

// Legend items (swatch, gap, label) in rows that fit `max_width` pixels: [first, last) per row.
std::vector<std::pair<std::size_t, std::size_t>> legend_rows(const std::vector<std::string>& labels,
                                                             double u, double max_width) {
  const double s = 0.9 * u, sw = 9.0 * u, gap = 2.5 * u, item_gap = 10.0 * u;
  std::vector<std::pair<std::size_t, std::size_t>> rows;
  double x = 0.0;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const double w = sw + gap + text_width(labels[i], s);
    if (rows.empty() || (x > 0.0 && x + item_gap + w > max_width)) {
      rows.emplace_back(i, i);
      x = 0.0;
    }
    x += (x > 0.0 ? item_gap : 0.0) + w;
    rows.back().second = i + 1;
  }
  return rows;
}

// The legend, centred under the title in as many rows as the width needs; `swatch(i, x, cy,
// w)` draws item i's marker in [x, x + w] at height cy.
template <typename Swatch>
void draw_legend(Canvas& canvas, double legend_y, double row_h, double u, int width,
                 const std::vector<std::string>& labels, Swatch swatch) {
  const double s = 0.9 * u, sw = 9.0 * u, gap = 2.5 * u, item_gap = 10.0 * u;
  const auto rows = legend_rows(labels, u, 0.94 * width);
  for (std::size_t row = 0; row < rows.size(); ++row) {
    const auto [first, last] = rows[row];
    double total = item_gap * static_cast<double>(last - first - 1);
    for (std::size_t i = first; i < last; ++i) total += sw + gap + text_width(labels[i], s);
    double x = 0.5 * (width - total);
    const double cy = legend_y + 6.0 * u + static_cast<double>(row) * row_h;
    for (std::size_t i = first; i < last; ++i) {
      swatch(i, x, cy, sw);
      x += sw + gap;
      canvas.text(labels[i], x, cy, s, grey(0.15f), HAlign::kLeft, VAlign::kMiddle);
      x += text_width(labels[i], s) + item_gap;
    }
  }
}

// `legend_rows` rows of legend; the plot's bottom leaves room for `label_lines` lines of
// category labels at `label_scale` (times u) and the x axis name below them.
Frame chart_frame(int width, int height, bool title, bool right_axis, int legend_rows = 1,
                  int label_lines = 1, double label_scale = 0.85) {
  Frame f;
  f.u = unit_scale(width, height);
  const double u = f.u;
  double y = 5.0 * u;
  if (title) {
    f.title_y = y;
    y += text_height(1.25 * u) + 6.0 * u;
  }
  f.legend_y = y;
  f.legend_row_h = text_height(0.9 * u) + 4.0 * u;
  y += 14.0 * u + (legend_rows - 1) * f.legend_row_h;
  const double tick_room = text_width("00000", 0.85 * u) + 22.0 * u;
  const double extra_lines = (label_lines - 1) * (text_height(label_scale * u) + 1.5 * u);
  f.plot = {tick_room, y, width - (right_axis ? tick_room : 10.0 * u),
            height - 30.0 * u - extra_lines};
  if (f.plot[2] - f.plot[0] < 32.0 || f.plot[3] - f.plot[1] < 32.0) {
    throw Error(
        fmt::format("chart: size {}x{} leaves no room for the plot: expected a larger "
                    "image (e.g. 400x300 or more)",
                    width, height));
  }
  return f;
}

// A white off-screen page and the canvas drawn on it (members in this order: the canvas is
// freed first, while its context is still current).
struct Page {
  OffscreenContext context;
  Canvas canvas;
  Page(int width, int height) : context(white(width, height)), canvas(width, height) {}
  static OffscreenContext white(int width, int height) {
    OffscreenContext c(width, height, 4);
    c.clear({1.0f, 1.0f, 1.0f, 1.0f});
    return c;
  }
};

void draw_title(Canvas& canvas, const std::string& title, const Frame& f) {
  if (title.empty()) return;
  canvas.text(title, 0.5 * canvas.width(), f.title_y, 1.25 * f.u, grey(0.12f), HAlign::kCenter);
}

void draw_frame(Canvas& canvas, const Frame& f) {
  const auto& r = f.plot;
  const double lw = 0.7 * f.u;
  const Rgba ink = grey(0.15f);
  canvas.line(r[0], r[1], r[2], r[1], lw, ink);
  canvas.line(r[2], r[1], r[2], r[3], lw, ink);
  canvas.line(r[2], r[3], r[0], r[3], lw, ink);
  canvas.line(r[0], r[3], r[0], r[1], lw, ink);
}

// A y axis: ticks and labels on the left (side < 0) or right (side > 0) of the plot, grid
// lines when asked; `to_pixel` maps a value to a pixel row.
template <typename ToPixel>
void draw_y_axis(Canvas& canvas, const Frame& f, const std::vector<double>& values,
                 const std::vector<std::string>& labels, const std::string& name, int side,
                 bool grid, const Rgba& ink, ToPixel to_pixel) {
  const auto& r = f.plot;
  const double u = f.u, tick = 3.0 * u, ts = 0.85 * u, lw = 0.7 * u;
  const double x = side < 0 ? r[0] : r[2];
  double widest = 0.0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double y = to_pixel(values[i]);
    if (grid) canvas.line(r[0], y, r[2], y, 0.5 * u, grey(0.88f));
    canvas.line(x, y, x + side * tick, y, lw, ink);
    canvas.text(labels[i], x + side * (tick + 2.0 * u), y, ts, ink,
                side < 0 ? HAlign::kRight : HAlign::kLeft, VAlign::kMiddle);
    widest = std::max(widest, text_width(labels[i], ts));
  }
  canvas.text(name, x + side * (tick + 5.0 * u + widest), 0.5 * (r[1] + r[3]), 0.95 * u, ink,
              HAlign::kCenter, side < 0 ? VAlign::kBottom : VAlign::kTop, true);
}

// The ticks of a value axis from zero, with headroom above `most` (the largest value) for the
// values printed over it; the last tick is the top of the plot. An axis is drawn with the
// ticks it took its top from (ticks of the top itself can differ: 0..9 by 1.5 re-ticked is
// 0..10 by 2, above the plot).
render_detail::Ticks value_ticks(double most) {
  return render_detail::nice_ticks_from_zero(most * 1.12, 6);
}

// The pixel row of v on a value axis from 0 (the plot's bottom) to `top` (its top).
double value_y(const Frame& f, double v, double top) {
  const auto& r = f.plot;
  return r[3] - (r[3] - r[1]) * v / top;
}

// A value axis from zero to `top` with value_ticks(most), named `name`, on `side` of the plot.
void draw_value_axis(Canvas& canvas, const Frame& f, double most, double top,
                     const std::string& name, int side, bool grid, const Rgba& ink) {
  const auto ticks = value_ticks(most);
  std::vector<std::string> labels;
  for (double v : ticks.values) labels.push_back(ticks.label(v));
  draw_y_axis(canvas, f, ticks.values, labels, name, side, grid, ink,
              [&](double v) { return value_y(f, v, top); });
}

// The category labels of a bar chart, each broken at spaces into lines that fit its slot
// (0.92 of it), at one scale for all (0.85 u, smaller when a single word would not fit; at
// least 0.5 u).
struct CategoryLabels {
  std::vector<std::vector<std::string>> lines;
  double scale = 0.85;  // times u
  int max_lines = 1;
};

CategoryLabels wrap_categories(const std::vector<std::string>& categories, double slot, double u) {
  CategoryLabels out;
  const double room = 0.92 * slot;
  // Pieces: words, and a word with underscores also broken after each ("informed_" "rrtstar"),
  // glued back without a space when they share a line.
  struct Piece {
    std::string text;
    bool glued;  // to the previous piece, without a space
  };
  std::vector<std::vector<Piece>> pieces(categories.size());
  double widest = 0.0;
  for (std::size_t i = 0; i < categories.size(); ++i) {
    std::string piece;
    bool glued = false;
    const auto end_piece = [&](bool next_glued) {
      if (!piece.empty()) {
        pieces[i].push_back({piece, glued});
        widest = std::max(widest, text_width(piece, 0.85 * u));
        piece.clear();
      }
      glued = next_glued;
    };
    for (const char c : categories[i]) {
      if (c == ' ') {
        end_piece(false);
      } else {
        piece += c;
        if (c == '_') end_piece(true);
      }
    }
    end_piece(false);
    if (pieces[i].empty()) pieces[i].push_back({"", false});
  }
  out.scale = widest > room ? std::max(0.5, 0.85 * room / widest) : 0.85;
  for (const auto& list : pieces) {
    std::vector<std::string> lines{list.front().text};
    for (std::size_t w = 1; w < list.size(); ++w) {
      const std::string joined = lines.back() + (list[w].glued ? "" : " ") + list[w].text;
      if (text_width(joined, out.scale * u) <= room) {
        lines.back() = joined;
      } else {
        lines.push_back(list[w].text);
      }
    }
    out.max_lines = std::max(out.max_lines, static_cast<int>(lines.size()));
    out.lines.push_back(std::move(lines));
  }
  return out;
}

// The category labels under the plot (one slot per category, each label's lines centred) and
// the x axis name below them.
void draw_categories(Canvas& canvas, const Frame& f, const CategoryLabels& categories,
                     const std::string& x_label) {
  const double u = f.u;
  const auto& r = f.plot;
  const Rgba ink = grey(0.15f);
  const double label_h = text_height(categories.scale * u) + 1.5 * u;
  const double slot = (r[2] - r[0]) / categories.lines.size();
  for (std::size_t i = 0; i < categories.lines.size(); ++i) {
    const auto& lines = categories.lines[i];
    for (std::size_t k = 0; k < lines.size(); ++k) {
      canvas.text(lines[k], r[0] + (i + 0.5) * slot, r[3] + 5.0 * u + k * label_h,
                  categories.scale * u, ink, HAlign::kCenter);
    }
  }
  canvas.text(
      x_label, 0.5 * (r[0] + r[2]),
      r[3] + 8.0 * u + text_height(categories.scale * u) + (categories.max_lines - 1) * label_h,
      0.95 * u, ink, HAlign::kCenter);
}

// The bar chart's frame with room for its wrapped category labels.
Frame bar_chart_frame(const BarLineChartData& data, int width, int height, CategoryLabels* labels) {
  const bool title = !data.title.empty(), line = !data.line_values.empty();
  const Frame first = chart_frame(width, height, title, line);
  const double slot = (first.plot[2] - first.plot[0]) / data.categories.size();
  *labels = wrap_categories(data.categories, slot, first.u);
  return chart_frame(width, height, title, line, 1, labels->max_lines, labels->scale);
}

}  // namespace

BarLineChartLayout bar_line_chart_layout(const BarLineChartData& data, int width, int height) {
  constexpr const char* kWhat = "bar/line chart";
  check_size(kWhat, width, height);
  const std::size_t n = data.categories.size();
  if (n == 0) throw Error(fmt::format("{}: no categories: expected at least one", kWhat));
  check_values(kWhat, "bar_values", data.bar_values, n, true);
  if (!data.line_values.empty()) check_values(kWhat, "line_values", data.line_values, n, true);
  CategoryLabels labels;
  const Frame f = bar_chart_frame(data, width, height, &labels);
  BarLineChartLayout l;
  l.plot_rect = f.plot;
  const double bar_max = *std::max_element(data.bar_values.begin(), data.bar_values.end());
  // Headroom for the printed values above the tallest bar.
  l.bar_axis_max = value_ticks(bar_max).values.back();
  if (!data.line_values.empty()) {
    const double line_max = *std::max_element(data.line_values.begin(), data.line_values.end());
    l.line_axis_max = value_ticks(line_max).values.back();
  }
  const auto& r = f.plot;
  const double slot = (r[2] - r[0]) / n;
  for (std::size_t i = 0; i < n; ++i) {
    const double cx = r[0] + (i + 0.5) * slot;
    const double top = r[3] - (r[3] - r[1]) * data.bar_values[i] / l.bar_axis_max;
    l.bars.push_back({cx - 0.3 * slot, top, cx + 0.3 * slot, r[3]});
  }
  return l;
}

namespace {

void draw_bars(Canvas& canvas, const Frame& f, const BarLineChartData& data,
               const BarLineChartLayout& l) {
  const double u = f.u;
  const auto& r = f.plot;
  const Rgba ink = grey(0.15f);
  const Rgba bar = rgba(data.bar_color);
  const Rgba bar_edge{data.bar_color[0] * 0.6f, data.bar_color[1] * 0.6f, data.bar_color[2] * 0.6f,
                      1.0f};
  for (std::size_t i = 0; i < l.bars.size(); ++i) {
    const auto& b = l.bars[i];
    canvas.rect(b[0], b[1], b[2], b[3], bar_edge);
    const double e = 0.6 * u;
    canvas.rect(b[0] + e, b[1] + e, b[2] - e, b[3], bar);
    canvas.text(render_detail::format_value(data.bar_values[i]), 0.5 * (b[0] + b[2]),
                b[1] - 3.0 * u, 0.8 * u, ink, HAlign::kCenter, VAlign::kBottom);
    canvas.line(0.5 * (b[0] + b[2]), r[3], 0.5 * (b[0] + b[2]), r[3] + 3.0 * u, 0.7 * u, ink);
  }
}

// The line over the bars, on its own axis on the right, each point's value beside it.
void draw_bar_chart_line(Canvas& canvas, const Frame& f, const BarLineChartData& data,
                         const BarLineChartLayout& l) {
  const double u = f.u;
  const auto& r = f.plot;
  const Rgba line = rgba(data.line_color);
  draw_value_axis(canvas, f, *std::max_element(data.line_values.begin(), data.line_values.end()),
                  l.line_axis_max, data.line_label, +1, false, line);
  const double slot = (r[2] - r[0]) / data.categories.size();
  auto line_y = [&](double v) { return value_y(f, v, l.line_axis_max); };
  std::vector<Eigen::Vector4d> points;
  for (std::size_t i = 0; i < data.line_values.size(); ++i) {
    points.push_back(canvas.at_pixel(r[0] + (i + 0.5) * slot, line_y(data.line_values[i])));
  }
  canvas.polyline(points, 1.3 * u, line);
  for (std::size_t i = 0; i < data.line_values.size(); ++i) {
    const double x = r[0] + (i + 0.5) * slot, y = line_y(data.line_values[i]);
    canvas.circle(x, y, 3.3 * u, grey(1.0f));
    canvas.circle(x, y, 2.6 * u, line);
    // The value to the right of the point, on a white backing so bars do not hide it.
    const std::string text = render_detail::format_value(data.line_values[i]) + data.line_unit;
    const double tx = x + 5.0 * u, ty = y - 5.0 * u;
    const double tw = text_width(text, 0.8 * u), th = text_height(0.8 * u);
    canvas.rect(tx - 1.0 * u, ty - th - 1.5 * u, tx + tw + 1.0 * u, ty + 1.5 * u,
                {1.0f, 1.0f, 1.0f, 0.85f});
    canvas.text(text, tx, ty, 0.8 * u, line, HAlign::kLeft, VAlign::kBottom);
  }
}

// The legend, centred under the title: the bars, and the line if there is one.
void draw_bar_line_legend(Canvas& canvas, const Frame& f, const BarLineChartData& data, int width) {
  const double u = f.u;
  const Rgba ink = grey(0.15f);
  const bool has_line = !data.line_values.empty();
  const double s = 0.9 * u, sw = 9.0 * u, gap = 2.5 * u, item_gap = 10.0 * u;
  double total = sw + gap + text_width(data.bar_label, s);
  if (has_line) total += item_gap + sw + gap + text_width(data.line_label, s);
  double x = 0.5 * (width - total);
  const double cy = f.legend_y + 6.0 * u;
  canvas.rect(x, cy - 3.0 * u, x + sw, cy + 3.0 * u, rgba(data.bar_color));
  x += sw + gap;
  canvas.text(data.bar_label, x, cy, s, ink, HAlign::kLeft, VAlign::kMiddle);
  x += text_width(data.bar_label, s) + item_gap;
  if (has_line) {
    const Rgba line = rgba(data.line_color);
    canvas.line(x, cy, x + sw, cy, 1.3 * u, line);
    canvas.circle(x + 0.5 * sw, cy, 2.6 * u, line);
    x += sw + gap;
    canvas.text(data.line_label, x, cy, s, ink, HAlign::kLeft, VAlign::kMiddle);
  }
}

}  // namespace

Image render_bar_line_chart(const BarLineChartData& data, int width, int height) {
  const BarLineChartLayout l = bar_line_chart_layout(data, width, height);
  CategoryLabels categories;
  const Frame f = bar_chart_frame(data, width, height, &categories);
  Page page(width, height);
  Canvas& canvas = page.canvas;
  draw_value_axis(canvas, f, *std::max_element(data.bar_values.begin(), data.bar_values.end()),
                  l.bar_axis_max, data.bar_label, -1, true, grey(0.15f));
  canvas.flush({});
  draw_bars(canvas, f, data, l);
  draw_categories(canvas, f, categories, data.x_label);
  canvas.flush({});
  if (!data.line_values.empty()) draw_bar_chart_line(canvas, f, data, l);
  draw_frame(canvas, f);
  draw_bar_line_legend(canvas, f, data, width);
  draw_title(canvas, data.title, f);
  canvas.flush({});
  return page.context.read_pixels();
}

namespace {

void check_grouped(const GroupedBarChartData& data, int width, int height) {
  constexpr const char* kWhat = "grouped bar chart";
  check_size(kWhat, width, height);
  if (data.categories.empty()) {
    throw Error(fmt::format("{}: no categories: expected at least one", kWhat));
  }
  if (data.series.empty()) throw Error(fmt::format("{}: no series: expected at least one", kWhat));
  for (const BarSeries& series : data.series) {
    if (series.values.size() != data.categories.size()) {
      throw Error(fmt::format("{}: series \"{}\" has {} values: expected one per category ({})",
                              kWhat, series.label, series.values.size(), data.categories.size()));
    }
    for (std::size_t i = 0; i < series.values.size(); ++i) {
      const double v = series.values[i];
      if (std::isinf(v) || v < 0.0) {
        throw Error(
            fmt::format("{}: series \"{}\" value {} = {}: expected a finite value >= 0 "
                        "(NaN: none)",
                        kWhat, series.label, i, v));
      }
    }
  }
}

std::vector<std::string> series_labels(const GroupedBarChartData& data) {
  std::vector<std::string> labels;
  for (const BarSeries& series : data.series) labels.push_back(series.label);
  return labels;
}

// The frame with room for the legend's rows and the wrapped category labels.
Frame grouped_frame(const GroupedBarChartData& data, int width, int height,
                    CategoryLabels* labels) {
  const auto rows = legend_rows(series_labels(data), unit_scale(width, height), 0.94 * width);
  const int legend = static_cast<int>(rows.size());
  const bool title = !data.title.empty();
  const Frame first = chart_frame(width, height, title, false, legend);
  const double slot = (first.plot[2] - first.plot[0]) / data.categories.size();
  *labels = wrap_categories(data.categories, slot, first.u);
  return chart_frame(width, height, title, false, legend, labels->max_lines, labels->scale);
}

double grouped_max(const GroupedBarChartData& data) {
  double most = 0.0;
  for (const BarSeries& series : data.series) {
    for (double v : series.values) {
      if (!std::isnan(v)) most = std::max(most, v);
    }
  }
  return most > 0.0 ? most : 1.0;
}

}  // namespace

GroupedBarChartLayout grouped_bar_chart_layout(const GroupedBarChartData& data, int width,
                                               int height) {
  check_grouped(data, width, height);
  CategoryLabels labels;
  const Frame f = grouped_frame(data, width, height, &labels);
  GroupedBarChartLayout l;
  l.plot_rect = f.plot;
  l.axis_max = value_ticks(grouped_max(data)).values.back();
  const auto& r = f.plot;
  const double slot = (r[2] - r[0]) / data.categories.size();
  const double bar = 0.8 * slot / data.series.size();
  for (std::size_t s = 0; s < data.series.size(); ++s) {
    l.bars.emplace_back();
    for (std::size_t i = 0; i < data.categories.size(); ++i) {
      const double v = data.series[s].values[i];
      const double x0 = r[0] + i * slot + 0.1 * slot + s * bar;
      const double top = std::isnan(v) ? r[3] : r[3] - (r[3] - r[1]) * v / l.axis_max;
      l.bars.back().push_back({x0, top, x0 + bar, r[3]});
    }
  }
  return l;
}

Image render_grouped_bar_chart(const GroupedBarChartData& data, int width, int height) {
  const GroupedBarChartLayout l = grouped_bar_chart_layout(data, width, height);
  CategoryLabels categories;
  const Frame f = grouped_frame(data, width, height, &categories);
  const double u = f.u;
  const Rgba ink = grey(0.15f);
  Page page(width, height);
  Canvas& canvas = page.canvas;
  draw_value_axis(canvas, f, grouped_max(data), l.axis_max, data.y_label, -1, true, ink);
  canvas.flush({});
  // Values above the bars: small enough for the bar's width.
  const double bar_w = l.bars.front().front()[2] - l.bars.front().front()[0];
  for (std::size_t s = 0; s < data.series.size(); ++s) {
    const Rgba color = rgba(path_palette(static_cast<int>(s)));
    for (std::size_t i = 0; i < data.categories.size(); ++i) {
      const auto& b = l.bars[s][i];
      const double v = data.series[s].values[i];
      const std::string text = std::isnan(v) ? "-" : fmt::format("{:.{}f}", v, data.decimals);
      if (!std::isnan(v)) canvas.rect(b[0], b[1], b[2], b[3], color);
      const double scale =
          std::min(0.75 * u, 0.75 * u * 0.95 * bar_w / std::max(1.0, text_width(text, 0.75 * u)));
      canvas.text(text, 0.5 * (b[0] + b[2]), b[1] - 2.0 * u, scale, ink, HAlign::kCenter,
                  VAlign::kBottom);
    }
  }
  draw_categories(canvas, f, categories, data.x_label);
  canvas.flush({});
  draw_frame(canvas, f);
  draw_legend(canvas, f.legend_y, f.legend_row_h, u, width, series_labels(data),
              [&](std::size_t i, double x, double cy, double sw) {
                canvas.rect(x, cy - 3.0 * u, x + sw, cy + 3.0 * u,
                            rgba(path_palette(static_cast<int>(i))));
              });
  draw_title(canvas, data.title, f);
  canvas.flush({});
  return page.context.read_pixels();
}

namespace {

// The data's extent, every point checked: finite, y > 0 on a log axis.
struct Extent {
  double x_lo = 1e300, x_hi = -1e300, y_lo = 1e300, y_hi = -1e300;
};

Extent line_chart_extent(const LineChartData& data) {
  constexpr const char* kWhat = "line chart";
  Extent e;
  std::size_t points = 0;
  for (std::size_t s = 0; s < data.series.size(); ++s) {
    const auto& series = data.series[s];
    if (series.x.size() != series.y.size()) {
      throw Error(
          fmt::format("{}: series {} (\"{}\") has {} x and {} y values: expected equal "
                      "counts",
                      kWhat, s, series.label, series.x.size(), series.y.size()));
    }
    for (std::size_t i = 0; i < series.x.size(); ++i) {
      const double x = series.x[i], y = series.y[i];
      if (!std::isfinite(x) || !std::isfinite(y) || (data.log_y && y <= 0.0)) {
        throw Error(fmt::format("{}: series \"{}\" point {} = ({}, {}): expected finite values{}",
                                kWhat, series.label, i, x, y, data.log_y ? ", y > 0" : ""));
      }
      e.x_lo = std::min(e.x_lo, x), e.x_hi = std::max(e.x_hi, x);
      e.y_lo = std::min(e.y_lo, y), e.y_hi = std::max(e.y_hi, y);
      ++points;
    }
  }
  if (points == 0) throw Error(fmt::format("{}: no points: expected at least one", kWhat));
  return e;
}

// The y axis of a line chart: its range in axis units (log10 y on a log axis), its ticks.
struct LineAxis {
  double lo = 0.0, hi = 0.0;
  std::vector<double> ticks;
  std::vector<std::string> labels;
};

LineAxis line_chart_y_axis(const LineChartData& data, const Extent& e) {
  LineAxis a;
  if (data.log_y) {
    a.lo = std::floor(std::log10(e.y_lo));
    a.hi = std::ceil(std::log10(e.y_hi));
    if (a.hi - a.lo < 1.0) a.hi = a.lo + 1.0;
    for (double p = a.lo; p <= a.hi + 1e-9; p += 1.0) {
      a.ticks.push_back(p);
      const int decimals = std::max(0, -static_cast<int>(p));
      a.labels.push_back(fmt::format("{:.{}f}", std::pow(10.0, p), decimals));
    }
  } else {
    const auto t = render_detail::nice_ticks_from_zero(e.y_hi * 1.08, 6);
    a.lo = std::min(0.0, e.y_lo);
    a.hi = t.values.back();
    for (double v : t.values) a.ticks.push_back(v), a.labels.push_back(t.label(v));
  }
  return a;
}

}  // namespace

Image render_line_chart(const LineChartData& data, int width, int height) {
  check_size("line chart", width, height);
  Extent e = line_chart_extent(data);
  std::vector<std::string> labels;
  for (const auto& series : data.series) labels.push_back(series.label);
  const double unit = unit_scale(width, height);
  const auto rows = legend_rows(labels, unit, 0.94 * width);
  const Frame f =
      chart_frame(width, height, !data.title.empty(), false, static_cast<int>(rows.size()));
  const double u = f.u;
  const auto& r = f.plot;
  const Rgba ink = grey(0.15f);
  if (e.x_hi - e.x_lo < 1e-12) e.x_lo -= 1.0, e.x_hi += 1.0;
  const double pad = 0.04 * (e.x_hi - e.x_lo);
  const double x_lo = e.x_lo - pad, x_hi = e.x_hi + pad;
  const LineAxis y = line_chart_y_axis(data, e);
  auto axis_y = [&](double v) { return data.log_y ? std::log10(v) : v; };
  auto px = [&](double x) { return r[0] + (r[2] - r[0]) * (x - x_lo) / (x_hi - x_lo); };
  auto py = [&](double a) { return r[3] - (r[3] - r[1]) * (a - y.lo) / (y.hi - y.lo); };

  Page page(width, height);
  Canvas& canvas = page.canvas;
  draw_y_axis(canvas, f, y.ticks, y.labels, data.y_label, -1, true, ink, py);
  const auto xt = render_detail::nice_ticks(x_lo, x_hi, 8);
  for (double v : xt.values) {
    canvas.line(px(v), r[1], px(v), r[3], 0.5 * u, grey(0.9f));
    canvas.line(px(v), r[3], px(v), r[3] + 3.0 * u, 0.7 * u, ink);
    canvas.text(xt.label(v), px(v), r[3] + 5.0 * u, 0.85 * u, ink, HAlign::kCenter);
  }
  canvas.flush({});
  for (std::size_t s = 0; s < data.series.size(); ++s) {
    const auto& series = data.series[s];
    const Rgba color = rgba(path_palette(static_cast<int>(s)));
    std::vector<Eigen::Vector4d> pts;
    for (std::size_t i = 0; i < series.x.size(); ++i) {
      pts.push_back(canvas.at_pixel(px(series.x[i]), py(axis_y(series.y[i]))));
    }
    canvas.polyline(pts, 1.3 * u, color);
    for (std::size_t i = 0; i < series.x.size(); ++i) {
      canvas.circle(px(series.x[i]), py(axis_y(series.y[i])), 3.0 * u, grey(1.0f));
      canvas.circle(px(series.x[i]), py(axis_y(series.y[i])), 2.4 * u, color);
    }
  }
  draw_frame(canvas, f);
  canvas.text(data.x_label, 0.5 * (r[0] + r[2]), r[3] + 8.0 * u + text_height(0.85 * u), 0.95 * u,
              ink, HAlign::kCenter);
  draw_legend(canvas, f.legend_y, f.legend_row_h, u, width, labels,
              [&](std::size_t i, double x, double cy, double sw) {
                const Rgba color = rgba(path_palette(static_cast<int>(i)));
                canvas.line(x, cy, x + sw, cy, 1.3 * u, color);
                canvas.circle(x + 0.5 * sw, cy, 2.4 * u, color);
              });
  draw_title(canvas, data.title, f);
  canvas.flush({});
  return page.context.read_pixels();
}

}  // namespace uavrhc
