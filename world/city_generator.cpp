#include "world/city_generator.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <fmt/format.h>

#include "world/mesh.h"

namespace uavrhc {

Scene generate_city(const CityOptions& o) {
  Scene scene;
  scene.name = fmt::format("city-{}-seed{}", o.buildings, o.seed);
  scene.map = Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0),
                                  Eigen::Vector3d(o.size_x, o.size_y, o.ceiling));
  scene.start.position = {5, 5, 0};
  scene.goal.position = {o.size_x - 5, o.size_y - 5, 20};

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
    b.mesh = box_mesh(Eigen::AlignedBox3d(Eigen::Vector3d(x0, y0, 0), Eigen::Vector3d(x0 + w, y0 + d, h)));
    scene.buildings.push_back(std::move(b));
    ++index;
  }
  return scene;
}

}  // namespace uavrhc
