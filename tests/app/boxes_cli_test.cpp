// `uavrhc boxes` (issue 11): the buildings' bounds, mesh defects and `--at-z`, end to end.
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "planner/scene.h"
#include "shell.h"

namespace fs = std::filesystem;

namespace {

using CliResult = uavrhc::test::ShellResult;

CliResult run_cli(const std::string& args) {
  static const std::filesystem::path dir = uavrhc::test::make_scratch("uavrhc_boxes_cli_test");
  return uavrhc::test::shell(std::string(UAVRHC_EXE) + " " + args, dir);
}

const std::string kScene = std::string(UAVRHC_SCENES_DIR) + "/paper_scene_one.json";

}  // namespace

TEST_CASE("boxes --at-z measures scene one's boxes against its buildings", "[app][cli][cover]") {
  const CliResult r = run_cli("boxes " + kScene + " --json --at-z 5");
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  // Expected from the scene's own triangles: axis-aligned blocks, so their bounding boxes are
  // the solids; at 5 m every block that spans it counts with its whole footprint.
  const uavrhc::Scene scene = uavrhc::load_scene(kScene);
  Eigen::AlignedBox3d all;
  double solid = 0.0;
  for (const auto& b : scene.world.buildings) {
    const Eigen::AlignedBox3d box = b.mesh.bounds();
    all.extend(box);
    if (box.min().z() <= 5.0 && box.max().z() > 5.0) {
      const Eigen::AlignedBox3d in_map = box.intersection(scene.world.map);
      solid += in_map.sizes().x() * in_map.sizes().y();
    }
  }
  REQUIRE(solid > 100.0);
  for (const auto& other : scene.world.buildings) {  // no overlaps: the sum is the union
    for (const auto& b : scene.world.buildings) {
      if (&b == &other) continue;
      const Eigen::AlignedBox3d x = b.mesh.bounds().intersection(other.mesh.bounds());
      REQUIRE((x.isEmpty() || x.sizes().x() * x.sizes().y() == 0.0));
    }
  }
  CHECK(j["cover"] == "bbox");
  for (int a = 0; a < 3; ++a) {
    CHECK(j["building_bounds"]["min"][a].get<double>() == all.min()[a]);
    CHECK(j["building_bounds"]["max"][a].get<double>() == all.max()[a]);
  }
  CHECK(j["at_z"]["solid_m2"].get<double>() == Approx(solid).epsilon(0.005));
  CHECK(j["at_z"]["blocked_m2"].get<double>() == 0.0);
  CHECK(j["at_z"]["enclosed_m2"].get<double>() == 0.0);  // no hollow building in scene one
  CHECK(j["at_z"]["uncovered_m2"].get<double>() == 0.0);
  CHECK(j["defects"]["solids_winding"].get<int>() == 6);
  CHECK(j["defects"]["boundary_edges"].get<int>() == 0);

  const CliResult table = run_cli("boxes " + kScene + " --at-z 5");
  REQUIRE(table.status == 0);
  CHECK_THAT(table.out, Catch::Contains("buildings' bounds before clipping: min ["));
  CHECK_THAT(table.out, Catch::Contains("at z = 5 m over the map (0.1 m raster)"));
  CHECK_THAT(table.out, Catch::Contains("enclosed air 0 m^2"));
  CHECK_THAT(table.out, Catch::Contains("mesh defects: "));
  CHECK(run_cli("boxes " + kScene + " --at-z nan").status == 2);
  CHECK(run_cli("boxes " + kScene + " --at-z high").status == 2);

  // A map the 0.1 m raster cannot hold (2,000 km square: 4 * 10^14 cells) is bad input, named,
  // not an allocation failure (it was "internal error: std::bad_alloc", exit 1).
  nlohmann::json huge = nlohmann::json::parse(std::ifstream(kScene));
  huge["map"]["min"] = {-1e6, -1e6, 0};
  huge["map"]["max"] = {1e6, 1e6, 40};
  huge["buildings"][0]["mesh"] =
      (fs::path(UAVRHC_SCENES_DIR) / huge["buildings"][0]["mesh"].get<std::string>()).string();
  const fs::path huge_file = uavrhc::test::make_scratch("uavrhc_boxes_cli_huge") / "huge.json";
  std::ofstream(huge_file) << huge.dump();
  const CliResult big = run_cli("boxes " + huge_file.string() + " --at-z 5");
  CHECK(big.status == 2);
  CHECK_THAT(big.err, Catch::Contains(huge_file.string() + ": /map: ") &&
                          Catch::Contains("too large for --at-z's 0.1 m raster"));
  CHECK(run_cli("boxes " + huge_file.string()).status == 0);  // without --at-z it loads
}
