#include "render/viewer_html.h"

#include <catch2/catch.hpp>
#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "render_test_util.h"
#include "world/error.h"

using uavrhc::ViewerRequest;

namespace {

// A decoder of our own (RFC 4648), to read back what the writer embedded.
std::vector<std::uint8_t> decode_base64(const std::string& s) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::vector<std::uint8_t> out;
  std::uint32_t acc = 0;
  int bits = 0;
  for (char c : s) {
    if (c == '=') break;
    const int v = value(c);
    REQUIRE(v >= 0);
    acc = (acc << 6) | static_cast<std::uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<std::uint8_t>((acc >> bits) & 0xff));
    }
  }
  return out;
}

template <typename T>
std::vector<T> decode_array(const std::string& b64) {
  const std::vector<std::uint8_t> bytes = decode_base64(b64);
  REQUIRE(bytes.size() % sizeof(T) == 0);
  std::vector<T> out(bytes.size() / sizeof(T));
  std::memcpy(out.data(), bytes.data(), bytes.size());  // little-endian host, as the page
  return out;
}

nlohmann::json embedded_data(const std::string& html) {
  const std::string start = "const UAVRHC_DATA = ";
  const std::size_t a = html.find(start);
  REQUIRE(a != std::string::npos);
  const std::size_t b = html.find(";\n</script>", a);
  REQUIRE(b != std::string::npos);
  return nlohmann::json::parse(html.substr(a + start.size(), b - a - start.size()));
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

}  // namespace

TEST_CASE("viewer_html embeds the scene, deterministically and self-contained",
          "[render][viewer]") {
  uavrhc::Scene scene = uavrhc::test::two_building_scene();
  // Vertices off the millimetre grid, to see the quantisation.
  for (auto& v : scene.world.buildings[0].mesh.vertices)
    v += Eigen::Vector3d(0.00031, -0.00042, 0.0);
  ViewerRequest request;
  request.world = &scene.world;
  request.mission = &scene.mission;
  request.paths.push_back(
      {uavrhc::test::fly(scene.mission.start.position, scene.mission.goal.position), "Straight",
       std::nullopt});
  uavrhc::TriangleMesh ground =
      uavrhc::box_mesh(Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(100, 80, 0)));
  request.terrain = {ground};

  const std::string html = uavrhc::viewer_html(request);
  CHECK(uavrhc::viewer_html(request) == html);
  CHECK(html.find("{{") == std::string::npos);                // every template marker filled
  CHECK(html.find("REVISION=\"111\"") != std::string::npos);  // three.js r111 inlined
  CHECK(html.find("OrbitControls") != std::string::npos);
  CHECK(html.find("Permission is hereby granted") != std::string::npos);  // its licence
  CHECK(html.find("<script src") == std::string::npos);
  CHECK(html.find("<link") == std::string::npos);

  const nlohmann::json d = embedded_data(html);
  const double q = d["quantum"];
  CHECK(q == 0.001);
  const auto centre = d["centre"];

  SECTION("building positions are the mesh's, on the millimetre grid") {
    const auto& layer = d["buildings"];
    const auto ints = decode_array<std::int32_t>(layer["positions"]);
    const auto indices = decode_array<std::uint32_t>(layer["indices"]);
    CHECK(layer["triangles"] == 24);
    CHECK(indices.size() == 72);
    CHECK(layer["vertices"] == 16);  // two boxes: shared corners
    REQUIRE(ints.size() == 48);
    std::vector<Eigen::Vector3d> decoded;
    for (std::size_t i = 0; i < ints.size(); i += 3) {
      decoded.emplace_back((ints[i] + layer["origin"][0].get<double>()) * q,
                           (ints[i + 1] + layer["origin"][1].get<double>()) * q,
                           (ints[i + 2] + layer["origin"][2].get<double>()) * q);
    }
    for (std::uint32_t i : indices) CHECK(i < decoded.size());
    int matched = 0;
    for (const auto& b : scene.world.buildings) {
      for (const auto& v : b.mesh.vertices) {
        double best = 1e9;
        for (const auto& w : decoded) best = std::min(best, (v - w).lpNorm<Eigen::Infinity>());
        CHECK(best <= 0.5 * q + 1e-12);
        ++matched;
      }
    }
    CHECK(matched >= 16);
  }

  SECTION("the terrain is its own layer") {
    REQUIRE(d["terrain"].is_object());
    CHECK(d["terrain"]["triangles"] == 12);
  }

  SECTION("trajectories are embedded exactly") {
    REQUIRE(d["paths"].size() == 1);
    const auto& p = d["paths"][0];
    CHECK(p["label"] == "Straight");
    const auto c = uavrhc::path_palette(0);
    CHECK(p["color"][0].get<double>() == Approx(c[0]));
    const auto f = decode_array<double>(p["data"]);
    const auto& samples = request.paths[0].trajectory.samples;
    REQUIRE(f.size() == 10 * samples.size());
    for (std::size_t i = 0; i < samples.size(); ++i) {
      CHECK(f[10 * i] == samples[i].t);
      for (int a = 0; a < 3; ++a) {
        CHECK(f[10 * i + 1 + a] == samples[i].position[a]);
        CHECK(f[10 * i + 4 + a] == samples[i].velocity[a]);
        CHECK(f[10 * i + 7 + a] == samples[i].acceleration[a]);
      }
    }
  }
  (void)centre;
}

TEST_CASE("viewer_html keeps labels inside their script and rejects bad requests",
          "[render][viewer]") {
  uavrhc::Scene scene = uavrhc::test::two_building_scene();
  ViewerRequest request;
  request.world = &scene.world;
  request.mission = &scene.mission;
  const std::string plain = uavrhc::viewer_html(request);
  request.paths.push_back(
      {uavrhc::test::fly(scene.mission.start.position, scene.mission.goal.position),
       "</script><script>alert(1)</script>", std::nullopt});
  request.title = "<b>title</b> {{DATA}}";
  const std::string html = uavrhc::viewer_html(request);
  CHECK(count(html, "</script>") == count(plain, "</script>"));
  CHECK(embedded_data(html)["paths"][0]["label"] == "</script><script>alert(1)</script>");
  CHECK(html.find("<title>&lt;b&gt;title&lt;/b&gt; {{DATA}}</title>") != std::string::npos);

  SECTION("no scene") {
    request.world = nullptr;
    REQUIRE_THROWS_WITH(uavrhc::viewer_html(request), Catch::Contains("world or mission is null"));
  }
  SECTION("an empty path") {
    request.paths.push_back({uavrhc::Trajectory{}, "empty", std::nullopt});
    REQUIRE_THROWS_WITH(uavrhc::viewer_html(request),
                        Catch::Contains("path 1 (\"empty\") has no samples"));
  }
  SECTION("a label that is not UTF-8 is an Error, not the JSON library's exception") {
    request.paths.back().label = "caf\xe9";
    REQUIRE_THROWS_AS(uavrhc::viewer_html(request), uavrhc::Error);
    REQUIRE_THROWS_WITH(uavrhc::viewer_html(request), Catch::Contains("is not valid UTF-8"));
  }
  SECTION("a bad quantum") {
    request.quantum_m = 0.0;
    REQUIRE_THROWS_WITH(uavrhc::viewer_html(request), Catch::Contains("quantum_m"));
  }
}

TEST_CASE("viewer_html: no name can end or comment out the data's script element",
          "[render][viewer]") {
  uavrhc::Scene scene = uavrhc::test::two_building_scene();
  scene.world.name = "<!--<script> & -->";
  ViewerRequest request;
  request.world = &scene.world;
  request.mission = &scene.mission;
  request.title = "<!--<script>";
  // U+2028 (LINE SEPARATOR) ended a string in JavaScript before ES2019.
  const std::string label = "</script><!--<script>\xe2\x80\xa8&amp;>";
  request.paths.push_back(
      {uavrhc::test::fly(scene.mission.start.position, scene.mission.goal.position), label,
       std::nullopt});
  const std::string html = uavrhc::viewer_html(request);
  const std::size_t a = html.find("const UAVRHC_DATA = "), b = html.find(";\n</script>", a);
  REQUIRE(b != std::string::npos);
  const std::string data = html.substr(a, b - a);
  for (const char* raw : {"<", ">", "&", "\xe2\x80\xa8"}) {
    CAPTURE(raw);
    CHECK(data.find(raw) == std::string::npos);
  }
  const nlohmann::json d = embedded_data(html);
  CHECK(d["scene"] == "<!--<script> & -->");
  CHECK(d["title"] == "<!--<script>");
  CHECK(d["paths"][0]["label"] == label);
  CHECK(html.find("<title>&lt;!--&lt;script&gt;</title>") != std::string::npos);
}

TEST_CASE("viewer_html: a layer wider than int32 quanta is embedded on a coarser grid",
          "[render][viewer]") {
  uavrhc::Scene scene = uavrhc::test::two_building_scene();
  // A stray building 5,000 km away: 5e9 quanta of 1 mm (it was "too large for int32").
  uavrhc::Building far;
  far.name = "far";
  far.mesh = uavrhc::box_mesh(
      Eigen::AlignedBox3d(Eigen::Vector3d(5e6, 0, 0), Eigen::Vector3d(5e6 + 10, 10, 10)));
  scene.world.buildings.push_back(far);
  ViewerRequest request;
  request.world = &scene.world;
  request.mission = &scene.mission;
  const nlohmann::json d = embedded_data(uavrhc::viewer_html(request));
  const auto& layer = d["buildings"];
  const double q = layer["quantum"];
  CHECK(q == 0.008);  // 1 mm doubled until 5e6 m / q <= 2^30
  const auto ints = decode_array<std::int32_t>(layer["positions"]);
  std::vector<Eigen::Vector3d> decoded;
  for (std::size_t i = 0; i < ints.size(); i += 3) {
    decoded.emplace_back((ints[i] + layer["origin"][0].get<double>()) * q,
                         (ints[i + 1] + layer["origin"][1].get<double>()) * q,
                         (ints[i + 2] + layer["origin"][2].get<double>()) * q);
  }
  for (const auto& b : scene.world.buildings) {
    for (const auto& v : b.mesh.vertices) {
      double best = 1e18;
      for (const auto& w : decoded) best = std::min(best, (v - w).lpNorm<Eigen::Infinity>());
      CHECK(best <= 0.5 * q + 1e-9);
    }
  }
}

TEST_CASE("viewer_html: its caps are refused before the page is built", "[render][viewer]") {
  uavrhc::Scene scene = uavrhc::test::two_building_scene();
  ViewerRequest request;
  request.world = &scene.world;
  request.mission = &scene.mission;
  REQUIRE_NOTHROW(uavrhc::check_viewer_request(request));
  SECTION("triangles") {
    // 12 + 12 triangles already; one mesh more to pass the cap by one.
    uavrhc::TriangleMesh& mesh = scene.world.buildings[0].mesh;
    mesh.triangles.resize(uavrhc::kViewerMaxTriangles - 11, mesh.triangles.front());
    REQUIRE_THROWS_WITH(uavrhc::check_viewer_request(request),
                        Catch::Contains("has 200001 triangles") &&
                            Catch::Contains("more than the viewer's 200000"));
    REQUIRE_THROWS_WITH(uavrhc::viewer_html(request), Catch::Contains("200001 triangles"));
  }
  SECTION("paths and samples") {
    uavrhc::Trajectory t =
        uavrhc::test::fly(scene.mission.start.position, scene.mission.goal.position);
    t.samples.resize(5000, t.samples.back());  // counted, not drawn
    const std::size_t per_path = t.samples.size();
    request.paths.assign(uavrhc::kViewerMaxPathSamples / per_path + 1, {t, "p", std::nullopt});
    REQUIRE(request.paths.size() <= uavrhc::kViewerMaxPaths);
    REQUIRE_THROWS_WITH(uavrhc::check_viewer_request(request),
                        Catch::Contains("path samples in all: more than the viewer's 250000"));
    request.paths.assign(
        uavrhc::kViewerMaxPaths + 1,
        {uavrhc::test::fly(scene.mission.start.position, scene.mission.goal.position), "p",
         std::nullopt});
    REQUIRE_THROWS_WITH(uavrhc::check_viewer_request(request),
                        Catch::Contains("101 paths: more than the viewer's 100"));
  }
}
