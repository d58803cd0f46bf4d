#include "render/scene_view.h"

#include <catch2/catch.hpp>
#include <cmath>

#include "render/image.h"
#include "render/offscreen_context.h"
#include "render_test_util.h"
#include "world/error.h"

using uavrhc::Camera;
using uavrhc::Image;
using uavrhc::PathInput;
using uavrhc::RenderRequest;
using uavrhc::View;
using uavrhc::test::colour_distance;

namespace {

constexpr int kTol = 4;  // 8-bit rounding of the float colours, with margin

RenderRequest request_for(const uavrhc::Scene& scene, View view, int w = 800, int h = 600) {
  RenderRequest request;
  request.world = &scene.world;
  request.mission = &scene.mission;
  request.view = view;
  request.width = w;
  request.height = h;
  request.title = "Render test";
  request.paths.push_back(
      {uavrhc::test::fly(scene.mission.start.position, scene.mission.goal.position), "Straight",
       std::nullopt});
  return request;
}

// Every channel of the pixel is the same multiple of the building colour: flat-lit building.
bool is_building_colour(const Image& image, const Eigen::Vector2d& at) {
  const auto* p = image.pixel(static_cast<int>(at.x()), static_cast<int>(at.y()));
  const auto base = uavrhc::building_color();
  const double k = p[2] / (255.0 * base[2]);
  if (k < 0.3 || k > 1.0001) return false;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(p[i] - k * base[i] * 255.0) > 3.0) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("path_points follows each step's parabola", "[render][scene]") {
  uavrhc::Trajectory t;
  t.dt = 2.0;
  t.samples.push_back({0, 0.0, {1, 2, 3}, {1, 0, -1}, {2, 0, 0.5}});
  // p(2) = p + v dt + a dt^2 / 2
  t.samples.push_back({1, 2.0, {1 + 2 + 4, 2, 3 - 2 + 1}, {5, 0, 0}, {0, 0, 0}});
  const auto points = uavrhc::path_points(t, 4);
  REQUIRE(points.size() == 5);
  // tau = 0.5: x = 1 + 0.5 + 0.25, z = 3 - 0.5 + 0.0625
  CHECK(points[1].x() == Approx(1.75));
  CHECK(points[1].z() == Approx(2.5625));
  CHECK(points[4].isApprox(t.samples[1].position));
}

TEST_CASE("start, goal, path, building and background land where the camera says",
          "[render][scene][projection]") {
  const uavrhc::Scene scene = uavrhc::test::two_building_scene();
  // Nothing stands between the camera and the checked points in any view: the line from start
  // to goal passes south-east of building b and north-west of building a, mid-path is near
  // (50, 40, 10), and no building covers it from above, the south-west, the south or the east.
  const View view = GENERATE(View::kTop, View::kIso, View::kFront, View::kSide);
  INFO("view " << uavrhc::to_string(view));
  RenderRequest request = request_for(scene, view);
  const Camera camera = uavrhc::camera_for(request);
  const Image image = uavrhc::render_scene(request);
  REQUIRE(image.width == 800);
  REQUIRE(image.height == 600);

  CHECK(colour_distance(image, project(camera, scene.mission.start.position),
                        uavrhc::start_color()) <= kTol);
  CHECK(colour_distance(image, project(camera, scene.mission.goal.position),
                        uavrhc::goal_color()) <= kTol);
  const auto& samples = request.paths[0].trajectory.samples;
  const auto& mid = samples[samples.size() / 2].position;
  CHECK(colour_distance(image, project(camera, mid), uavrhc::path_palette(0)) <= kTol);
  // A pixel of the image's bottom-left corner region is background (white).
  CHECK(colour_distance(image, {2.5, 597.5}, {1.0f, 1.0f, 1.0f}) == 0);

  if (view == View::kTop) {
    // The projected centre of building a's roof carries the (lit) building colour.
    CHECK(is_building_colour(image, project(camera, {62.5, 15.0, 25.0})));
    // Ground away from buildings, paths and grid lines (not on a multiple of 5 m) is white.
    CHECK(colour_distance(image, project(camera, {87.0, 13.0, 0.0}), {1.0f, 1.0f, 1.0f}) == 0);
  }
  if (view == View::kFront) {
    // Building a stands in front (y = 5..25) at x = 55..70, z up to 25: its face shows.
    CHECK(is_building_colour(image, project(camera, {62.5, 5.0, 12.0})));
  }
}

TEST_CASE("translucent buildings let a path behind them show through", "[render][scene]") {
  const uavrhc::Scene scene = uavrhc::test::two_building_scene();
  RenderRequest request = request_for(scene, View::kFront);
  // A straight east-west path at y = 50, z = 12: behind building a (y = 5..25, x = 55..70,
  // up to 25 m) as seen by the front camera, which looks north.
  request.paths.push_back({uavrhc::test::fly({40, 50, 12}, {90, 50, 12}), "Behind", std::nullopt});
  const Camera camera = uavrhc::camera_for(request);
  const Eigen::Vector2d at = project(camera, {62.5, 50.0, 12.0});
  const Image opaque = uavrhc::render_scene(request);
  request.translucent_buildings = true;
  const Image glass = uavrhc::render_scene(request);
  CHECK(is_building_colour(opaque, at));
  const auto path = uavrhc::path_palette(1);
  const int d_opaque = colour_distance(opaque, at, path);
  const int d_glass = colour_distance(glass, at, path);
  INFO("distance to the path colour: opaque " << d_opaque << ", translucent " << d_glass);
  CHECK(d_glass + 40 < d_opaque);
  CHECK(d_glass > kTol);  // tinted by the building in front, not drawn over it
}

TEST_CASE("rendering is deterministic to the byte", "[render][scene][determinism]") {
  const uavrhc::Scene scene = uavrhc::test::two_building_scene();
  RenderRequest request = request_for(scene, View::kIso, 640, 480);
  request.translucent_buildings = true;
  request.paths.push_back({uavrhc::test::fly({5, 5, 10}, {50, 75, 30}), "Second", std::nullopt});
  const std::string a = uavrhc::encode_png(uavrhc::render_scene(request));
  const std::string b = uavrhc::encode_png(uavrhc::render_scene(request));
  CHECK(a == b);
  // A reused context gives the same bytes as a fresh one, and leaves no GL error.
  uavrhc::OffscreenContext context(640, 480, 4);
  const std::string c = uavrhc::encode_png(uavrhc::render_scene(context, request));
  const std::string d = uavrhc::encode_png(uavrhc::render_scene(context, request));
  CHECK(c == a);
  CHECK(d == a);
  REQUIRE_NOTHROW(context.check_errors("after two renders"));
}

TEST_CASE("box wireframes are drawn where the boxes are", "[render][scene]") {
  const uavrhc::Scene scene = uavrhc::test::two_building_scene();
  RenderRequest request = request_for(scene, View::kTop);
  uavrhc::ObstacleSet boxes;
  uavrhc::ObstacleBox box;
  box.building = "free-standing";
  box.raw = uavrhc::TurnedBox(
      Eigen::AlignedBox3d(Eigen::Vector3d(83, 32, 0), Eigen::Vector3d(91, 41, 10)));
  box.inflated = box.raw;
  boxes.boxes.push_back(box);
  const Camera camera = uavrhc::camera_for(request);
  const Image without = uavrhc::render_scene(request);
  request.boxes = &boxes;
  const Image with = uavrhc::render_scene(request);
  // The box's west edge (x = 83, off the 5 m grid lines) at y = 36.5 is drawn; its inside is
  // not.
  const Eigen::Vector2d edge = project(camera, {83.0, 36.5, 10.0});
  const Eigen::Vector2d inside = project(camera, {87.0, 37.0, 10.0});
  CHECK(colour_distance(without, edge, {1.0f, 1.0f, 1.0f}) == 0);
  CHECK(colour_distance(with, edge, {1.0f, 1.0f, 1.0f}) > 40);
  CHECK(colour_distance(with, inside, {1.0f, 1.0f, 1.0f}) == 0);
}

TEST_CASE("render requests are checked", "[render][scene]") {
  const uavrhc::Scene scene = uavrhc::test::two_building_scene();
  RenderRequest request = request_for(scene, View::kTop);
  RenderRequest no_scene = request;
  no_scene.world = nullptr;
  REQUIRE_THROWS_WITH(uavrhc::render_scene(no_scene), Catch::Contains("world or mission is null"));
  RenderRequest bad_size = request;
  bad_size.width = 0;
  REQUIRE_THROWS_WITH(uavrhc::render_scene(bad_size), Catch::Contains("expected positive"));
  RenderRequest empty_path = request;
  empty_path.paths.push_back({uavrhc::Trajectory{}, "empty", std::nullopt});
  REQUIRE_THROWS_WITH(uavrhc::render_scene(empty_path),
                      Catch::Contains("(\"empty\") has no samples"));
  RenderRequest tiny = request;
  tiny.width = 60;
  tiny.height = 40;
  REQUIRE_THROWS_WITH(uavrhc::render_scene(tiny), Catch::Contains("leaves no room"));
  uavrhc::OffscreenContext small(100, 100, 1);
  REQUIRE_THROWS_WITH(uavrhc::render_scene(small, request), Catch::Contains("context is 100x100"));
  REQUIRE_THROWS_WITH(uavrhc::parse_view("diagonal"), Catch::Contains("iso, top, front, side"));
  CHECK(uavrhc::parse_view("front") == View::kFront);
}

TEST_CASE("a scene without paths renders its buildings", "[render][scene]") {
  const uavrhc::Scene scene = uavrhc::test::two_building_scene();
  RenderRequest request = request_for(scene, View::kTop, 500, 400);
  request.paths.clear();
  const Camera camera = uavrhc::camera_for(request);
  const Image image = uavrhc::render_scene(request);
  CHECK(image.width == 500);
  CHECK(image.height == 400);
  CHECK(is_building_colour(image, project(camera, {27.5, 60.0, 30.0})));
}
