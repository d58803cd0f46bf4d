#include "planner/city_generator.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "world/mesh.h"

namespace uavrhc {

Scene generate_city(const CityOptions& o) {
  Scene scene;
  scene.world.name = fmt::format("city-{}-seed{}", o.buildings, o.seed);
  scene.world.map =
      Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(o.size_x, o.size_y, o.ceiling));
  scene.mission.start.position = {5, 5, 0};
  scene.mission.goal.position = {o.size_x - 5, o.size_y - 5, 20};
  scene.planner.preset = Preset::kPaper;

  // A grid with enough cells for the buildings plus the two kept free at the corners.
  const int cells_needed = o.buildings + 2;
  const int nx = static_cast<int>(std::ceil(std::sqrt(cells_needed * o.size_x / o.size_y)));
  const int ny = static_cast<int>(std::ceil(static_cast<double>(cells_needed) / nx));
  const double cx = o.size_x / nx, cy = o.size_y / ny;

  // std::mt19937 is specified exactly by the standard; the distributions are not, so values
  // are drawn from raw integers to keep cities identical across standard libraries.
  std::mt19937 rng(o.seed);
  auto uniform = [&rng](double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(rng()) / 4294967296.0);
  };
  std::vector<std::pair<int, int>> cells;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const bool start_cell = i == 0 && j == 0;
      const bool goal_cell = i == nx - 1 && j == ny - 1;
      if (!start_cell && !goal_cell) cells.emplace_back(i, j);
    }
  }
  // Deterministic shuffle (Fisher-Yates with raw draws), then keep the first `buildings`.
  for (std::size_t k = cells.size(); k > 1; --k) {
    std::swap(cells[k - 1], cells[static_cast<std::size_t>(rng() % k)]);
  }
  cells.resize(std::min(cells.size(), static_cast<std::size_t>(o.buildings)));
  std::sort(cells.begin(), cells.end(), [](const auto& a, const auto& b) {
    return a.second != b.second ? a.second < b.second : a.first < b.first;
  });
  int index = 0;
  for (const auto& [i, j] : cells) {
    const double half = o.street / 2;
    const double w = uniform(0.45, 0.9) * (cx - o.street);
    const double d = uniform(0.45, 0.9) * (cy - o.street);
    const double x0 = i * cx + half + uniform(0, cx - o.street - w);
    const double y0 = j * cy + half + uniform(0, cy - o.street - d);
    const double h = uniform(o.min_height, o.max_height);
    Building b;
    b.name = fmt::format("g{:03d}", index);
    b.source_index = index;
    b.mesh = box_mesh(
        Eigen::AlignedBox3d(Eigen::Vector3d(x0, y0, 0), Eigen::Vector3d(x0 + w, y0 + d, h)));
    scene.world.buildings.push_back(std::move(b));
    ++index;
  }
  return scene;
}

namespace {

// A street segment between neighbouring crossings a and b (of a cx x cy grid of them, row by
// row), from crossing (i, j) along x or along y.
struct Segment {
  int a, b;
  bool along_x;
  int i, j;
};

std::vector<Segment> street_segments(int cx, int cy) {
  std::vector<Segment> segments;
  for (int j = 0; j < cy; ++j)
    for (int i = 0; i < cx; ++i) {
      if (i + 1 < cx) segments.push_back({j * cx + i, j * cx + i + 1, true, i, j});
      if (j + 1 < cy) segments.push_back({j * cx + i, (j + 1) * cx + i, false, i, j});
    }
  return segments;
}

// Whether the open segments connect all `crossings` (a depth-first search from crossing 0).
bool connected(const std::vector<Segment>& segments, const std::vector<bool>& closed,
               int crossings) {
  std::vector<int> seen(static_cast<std::size_t>(crossings), 0), stack{0};
  seen[0] = 1;
  int count = 1;
  while (!stack.empty()) {
    const int u = stack.back();
    stack.pop_back();
    for (std::size_t s = 0; s < segments.size(); ++s) {
      if (closed[s] || (segments[s].a != u && segments[s].b != u)) continue;
      const int v = segments[s].a == u ? segments[s].b : segments[s].a;
      if (!seen[static_cast<std::size_t>(v)]) {
        seen[static_cast<std::size_t>(v)] = 1;
        ++count;
        stack.push_back(v);
      }
    }
  }
  return count == crossings;
}

}  // namespace

Scene generate_street_city(const StreetCityOptions& o) {
  Scene scene;
  scene.world.name = fmt::format("street-grid-{}x{}-seed{}", o.blocks_x, o.blocks_y, o.seed);
  const double pitch = o.block + o.street;
  const double size_x = o.street + o.blocks_x * pitch, size_y = o.street + o.blocks_y * pitch;
  scene.world.map =
      Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(size_x, size_y, o.ceiling));
  auto crossing = [&](int i, int j) {
    return Eigen::Vector3d(o.street / 2 + i * pitch, o.street / 2 + j * pitch, o.ceiling / 2);
  };
  scene.mission.start.position = crossing(0, 0);
  scene.mission.goal.position = crossing(o.blocks_x, o.blocks_y);
  // Every planner setting at its default (issue 30): the `auto` preset chooses them.
  std::mt19937 rng(o.seed);
  auto uniform = [&rng](double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(rng()) / 4294967296.0);
  };
  int index = 0;
  auto add = [&](const std::string& name, const Eigen::AlignedBox3d& box) {
    Building b;
    b.name = name;
    b.source_index = index++;
    b.mesh = box_mesh(box);
    scene.world.buildings.push_back(std::move(b));
  };
  for (int j = 0; j < o.blocks_y; ++j) {
    for (int i = 0; i < o.blocks_x; ++i) {
      const bool low = uniform(0, 1) < o.low_fraction;
      const double h = low ? uniform(0.3, 0.5) * o.ceiling : uniform(1.5, 4.0) * o.ceiling;
      const double x0 = o.street + i * pitch, y0 = o.street + j * pitch;
      add(fmt::format("block_{}_{}", i, j),
          Eigen::AlignedBox3d(Eigen::Vector3d(x0, y0, 0),
                              Eigen::Vector3d(x0 + o.block, y0 + o.block, h)));
    }
  }
  // Street segments between neighbouring crossings; close some, keeping every crossing
  // connected (checked by a breadth-first search over the crossings).
  const std::vector<Segment> segments = street_segments(o.blocks_x + 1, o.blocks_y + 1);
  std::vector<bool> closed(segments.size(), false);
  for (std::size_t s = 0; s < segments.size(); ++s) {
    if (uniform(0, 1) >= o.closed_fraction) continue;
    closed[s] = true;
    if (!connected(segments, closed, (o.blocks_x + 1) * (o.blocks_y + 1))) {
      closed[s] = false;
      continue;
    }
    // The wall fills the street between the two blocks beside the segment, full height.
    const Segment& g = segments[s];
    const double x0 = o.street + g.i * pitch, y0 = o.street + g.j * pitch;
    const double top = 4.0 * o.ceiling;
    const Eigen::AlignedBox3d wall =
        g.along_x ? Eigen::AlignedBox3d(Eigen::Vector3d(x0, y0 - o.street, 0),
                                        Eigen::Vector3d(x0 + o.block, y0, top))
                  : Eigen::AlignedBox3d(Eigen::Vector3d(x0 - o.street, y0, 0),
                                        Eigen::Vector3d(x0, y0 + o.block, top));
    add(fmt::format("wall_{}", s), wall);
  }
  return scene;
}

}  // namespace uavrhc
