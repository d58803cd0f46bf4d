// libFuzzer harness: a trajectory CSV through the viewer's writer (`uavrhc view SCENE
// TRAJECTORY.csv`): the reader's checks, then the page built from what it accepted. The input
// is a label (its path's name and the page's title), a NUL byte, then the CSV. Any exception
// other than uavrhc::Error is a finding, and so is a page whose embedded data holds a raw '<'
// (a name that could end or comment out its script element).
#include <cstddef>
#include <cstdint>
#include <string>

#include "render/viewer_html.h"
#include "world/error.h"
#include "world/mesh.h"
#include "world/trajectory.h"

namespace {

struct Fixture {
  uavrhc::World world;
  uavrhc::Mission mission;
  Fixture() {
    world.name = "fuzz";
    world.map = Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(100, 100, 50));
    uavrhc::Building b;
    b.name = "block";
    b.mesh = uavrhc::box_mesh(
        Eigen::AlignedBox3d(Eigen::Vector3d(40, 40, 0), Eigen::Vector3d(60, 60, 30)));
    world.buildings.push_back(b);
    mission.start.position = Eigen::Vector3d(10, 10, 5);
    mission.goal.position = Eigen::Vector3d(90, 90, 5);
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const Fixture fixture;
  std::string text(reinterpret_cast<const char*>(data), size);
  const std::size_t nul = text.find('\0');
  const std::string label = nul == std::string::npos ? "fuzz" : text.substr(0, nul);
  if (nul != std::string::npos) text.erase(0, nul + 1);
  try {
    uavrhc::ViewerRequest request;
    request.world = &fixture.world;
    request.mission = &fixture.mission;
    request.paths.push_back({uavrhc::parse_trajectory_csv(std::move(text), "fuzz.csv"), label, {}});
    request.title = label;
    const std::string html = uavrhc::viewer_html(request);
    // The element itself: a label may hold the words "const UAVRHC_DATA = " (the title shows
    // them), never a raw '<' after them.
    const std::size_t a = html.find("<script>\nconst UAVRHC_DATA = ");
    const std::size_t b = html.find(";\n</script>", a);
    if (a == std::string::npos || b == std::string::npos || html.find('<', a + 1) < b) {
      __builtin_trap();
    }
  } catch (const uavrhc::Error&) {
  }
  return 0;
}
