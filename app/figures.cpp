#include "app/figures.h"

#include <fmt/format.h>

#include "planner/strategy.h"
#include "render/chart.h"
#include "render/image.h"
#include "render/offscreen_context.h"
#include "render/scene_view.h"

namespace uavrhc::app {
namespace {

constexpr int kWidth = 1600;
constexpr int kHeight = 1200;

constexpr View kRunViews[] = {View::kIso, View::kTop, View::kFront};
constexpr View kCompareViews[] = {View::kIso, View::kTop};

std::string run_figure(View view) { return to_string(view) + ".png"; }
std::string compare_figure(View view) { return fmt::format("paths_{}.png", to_string(view)); }
std::string adaptive_figure(int n) { return fmt::format("adaptive_vs_N{}.png", n); }
constexpr const char* kChartFile = "chart.png";

PathInput path_of(const StrategyOutcome& o) {
  return PathInput{o.result.trajectory, strategy_label(o.result), std::nullopt};
}

void render_to(const RenderRequest& request, const std::filesystem::path& file) {
  write_png(file, render_scene(request));
}

}  // namespace

std::vector<std::string> run_figure_files() {
  std::vector<std::string> files;
  for (View view : kRunViews) files.push_back(run_figure(view));
  return files;
}

std::vector<std::string> compare_figure_files(const std::vector<int>& horizons) {
  std::vector<std::string> files;
  for (View view : kCompareViews) files.push_back(compare_figure(view));
  for (int n : horizons) files.push_back(adaptive_figure(n));
  files.push_back(kChartFile);
  return files;
}

void write_run_figures(const Scene& scene, const ObstacleSet& obstacles,
                       const StrategyOutcome& outcome, const std::filesystem::path& dir) {
  (void)obstacles;
  RenderRequest request;
  request.world = &scene.world;
  request.mission = &scene.mission;
  request.paths = {path_of(outcome)};
  request.width = kWidth;
  request.height = kHeight;
  request.translucent_buildings = true;
  for (View view : kRunViews) {
    request.view = view;
    request.title = fmt::format("{}: {} ({} view)", scene.world.name,
                                strategy_label(outcome.result), to_string(view));
    render_to(request, dir / run_figure(view));
  }
}

void write_compare_figures(const Scene& scene, const ObstacleSet& obstacles,
                           const std::vector<StrategyOutcome>& outcomes,
                           const std::filesystem::path& dir) {
  (void)obstacles;
  RenderRequest request;
  request.world = &scene.world;
  request.mission = &scene.mission;
  request.width = kWidth;
  request.height = kHeight;
  request.translucent_buildings = true;

  // Figure 1: every strategy, iso and top.
  for (const StrategyOutcome& o : outcomes) request.paths.push_back(path_of(o));
  for (View view : kCompareViews) {
    request.view = view;
    request.title = fmt::format("{}: all strategies ({} view)", scene.world.name, to_string(view));
    render_to(request, dir / compare_figure(view));
  }

  // Figure 2: the path of the strategy drawn against the fixed horizons (the adaptive one) and
  // each fixed N, same colours as Figure 1.
  const StrategyOutcome* against = nullptr;
  int against_index = 0;
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    if (strategy_info(outcomes[i].result.strategy).against_fixed) {
      against = &outcomes[i];
      against_index = static_cast<int>(i);
    }
  }
  if (against != nullptr) {
    const std::string label = strategy_label(against->result);
    for (std::size_t i = 0; i < outcomes.size(); ++i) {
      const RunResult& r = outcomes[i].result;
      if (!strategy_info(r.strategy).fixed_horizon) continue;
      request.paths = {
          PathInput{r.trajectory, strategy_label(r), path_palette(static_cast<int>(i))},
          PathInput{against->result.trajectory, label, path_palette(against_index)}};
      request.view = View::kIso;
      request.title =
          fmt::format("{}: {} against N = {}", scene.world.name, label, r.horizon.value_or(0));
      render_to(request, dir / adaptive_figure(r.horizon.value_or(0)));
    }
  }

  // Figure 3: cost per strategy (bars) and mean solve time (line).
  BarLineChartData chart;
  bool any_not_reached = false;
  for (const StrategyOutcome& o : outcomes) {
    const RunResult& r = o.result;
    // Short labels so that eleven categories fit side by side; "*" marks a run that did not
    // reach the goal (explained in the title).
    const StrategyInfo& info = strategy_info(r.strategy);
    std::string label = info.short_label.empty() ? strategy_label(r) : info.short_label;
    if (!r.reached) {
      label += "*";
      any_not_reached = true;
    }
    chart.categories.push_back(label);
    chart.bar_values.push_back(r.cost);
    chart.line_values.push_back(figures(r).mean_s);
  }
  chart.title = fmt::format("{}: cost and mean in-flight solve time per strategy{}",
                            scene.world.name, any_not_reached ? " (* goal not reached)" : "");
  write_png(dir / kChartFile, render_bar_line_chart(chart, kWidth, 1000));
}

void write_render(const Scene& scene, const std::optional<ObstacleSet>& boxes,
                  const std::vector<std::pair<Trajectory, std::string>>& paths,
                  const std::string& view, int width, int height, bool translucent,
                  const std::string& title, const std::filesystem::path& file) {
  RenderRequest request;
  request.world = &scene.world;
  request.mission = &scene.mission;
  for (const auto& [trajectory, label] : paths) request.paths.push_back({trajectory, label, {}});
  request.view = parse_view(view);
  request.width = width;
  request.height = height;
  request.translucent_buildings = translucent;
  request.boxes = boxes ? &*boxes : nullptr;
  request.title = title;
  render_to(request, file);
}

}  // namespace uavrhc::app
