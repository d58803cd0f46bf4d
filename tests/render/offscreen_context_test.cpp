#include "render/offscreen_context.h"

#include <unistd.h>

#include <catch2/catch.hpp>
#include <fstream>
#include <utility>

#include "world/error.h"

using uavrhc::Image;
using uavrhc::OffscreenContext;

namespace {

long resident_kib() {
  std::ifstream statm("/proc/self/statm");
  long size = 0, resident = 0;
  statm >> size >> resident;
  return resident * (::sysconf(_SC_PAGESIZE) / 1024);
}

bool all_pixels(const Image& image, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  for (std::size_t i = 0; i < image.rgba.size(); i += 4) {
    if (image.rgba[i] != r || image.rgba[i + 1] != g || image.rgba[i + 2] != b ||
        image.rgba[i + 3] != 255) {
      return false;
    }
  }
  return true;
}

}  // namespace

TEST_CASE("an offscreen context is llvmpipe with the requested size", "[render][context]") {
  OffscreenContext context(320, 200, 4);
  CHECK(context.width() == 320);
  CHECK(context.height() == 200);
  CHECK(context.samples() == 4);
  // Not NULL and not the "GL calls go nowhere" failure of libGL linked next to OSMesa.
  CHECK_THAT(context.renderer(), Catch::Contains("llvmpipe"));
  context.clear({1.0f, 0.0f, 0.0f, 1.0f});
  const Image image = context.read_pixels();
  CHECK(image.width == 320);
  CHECK(image.height == 200);
  CHECK(all_pixels(image, 255, 0, 0));
  REQUIRE_NOTHROW(context.check_errors("test"));
}

TEST_CASE("two contexts at once keep their own framebuffers", "[render][context]") {
  OffscreenContext a(64, 48, 4);
  OffscreenContext b(80, 40, 1);
  a.clear({0.0f, 0.0f, 1.0f, 1.0f});
  b.clear({0.0f, 1.0f, 0.0f, 1.0f});
  const Image ia = a.read_pixels();  // a made current again after b
  const Image ib = b.read_pixels();
  CHECK(ia.width == 64);
  CHECK(ib.width == 80);
  CHECK(all_pixels(ia, 0, 0, 255));
  CHECK(all_pixels(ib, 0, 255, 0));
}

TEST_CASE("a moved context works and the moved-from one refuses clearly", "[render][context]") {
  OffscreenContext a(32, 32);
  OffscreenContext b = std::move(a);
  b.clear({1.0f, 1.0f, 1.0f, 1.0f});
  CHECK(all_pixels(b.read_pixels(), 255, 255, 255));
  CHECK(a.width() == 0);  // NOLINT(bugprone-use-after-move): documented moved-from state
  REQUIRE_THROWS_WITH(a.make_current(), Catch::Contains("moved from"));
  OffscreenContext c(16, 16);
  c = std::move(b);  // c's old context is destroyed
  CHECK(c.width() == 32);
  CHECK(all_pixels(c.read_pixels(), 255, 255, 255));
}

// Under AddressSanitizer freed blocks stay resident in its quarantine (256 MB by default), so
// the leak test flies more contexts against a wider bound there.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAsan = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAsan = true;
#else
constexpr bool kAsan = false;
#endif
#else
constexpr bool kAsan = false;
#endif

TEST_CASE("creating and destroying contexts does not leak", "[render][context]") {
  // Each 800x600 4x context holds about 20 MB of framebuffers: 20 leaked ones would add
  // 400 MB (under ASan: 40 would add 800 MB, against the quarantine's 256 MB at most). The
  // first contexts warm up Mesa's caches, so measure after them.
  const int contexts = kAsan ? 40 : 20;
  const long bound_kib = (kAsan ? 300 : 60) * 1024;
  for (int i = 0; i < 3; ++i) {
    OffscreenContext warm(800, 600, 4);
    warm.clear({0.5f, 0.5f, 0.5f, 1.0f});
    (void)warm.read_pixels();
  }
  const long before = resident_kib();
  for (int i = 0; i < contexts; ++i) {
    OffscreenContext context(800, 600, 4);
    context.clear({0.5f, 0.5f, 0.5f, 1.0f});
    (void)context.read_pixels();
  }
  const long after = resident_kib();
  INFO("resident before " << before << " KiB, after " << after << " KiB");
  CHECK(after - before < bound_kib);
}

TEST_CASE("bad context parameters throw uavrhc::Error", "[render][context]") {
  REQUIRE_THROWS_WITH(OffscreenContext(0, 10), Catch::Contains("expected positive"));
  REQUIRE_THROWS_WITH(OffscreenContext(10, -1), Catch::Contains("expected positive"));
  REQUIRE_THROWS_WITH(OffscreenContext(10, 10, 0), Catch::Contains("samples"));
  REQUIRE_THROWS_WITH(OffscreenContext(10, 10, 1024), Catch::Contains("at most"));
  REQUIRE_THROWS_WITH(OffscreenContext(100000, 10), Catch::Contains("at most"));
}
