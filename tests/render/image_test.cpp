#include "render/image.h"

#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "world/error.h"

namespace fs = std::filesystem;
using uavrhc::Image;

namespace {

Image gradient(int w, int h) {
  Image image{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h * 4)};
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = image.rgba.data() + (static_cast<std::size_t>(y) * w + x) * 4;
      p[0] = static_cast<std::uint8_t>(x * 7);
      p[1] = static_cast<std::uint8_t>(y * 13);
      p[2] = static_cast<std::uint8_t>((x + y) * 3);
      p[3] = 255;
    }
  }
  return image;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("uavrhc_render_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

}  // namespace

TEST_CASE("PNG round trip keeps every pixel and row order", "[render][png]") {
  const Image image = gradient(37, 23);
  const fs::path dir = fresh_dir("png");
  const fs::path file = dir / "sub" / "g.png";  // parent folders are created
  uavrhc::write_png(file, image);
  const Image back = uavrhc::read_png(file);
  CHECK(back.width == 37);
  CHECK(back.height == 23);
  CHECK(back.rgba == image.rgba);
  // Row 0 is the top row: its green channel is y * 13 = 0.
  CHECK(back.pixel(5, 0)[1] == 0);
  CHECK(back.pixel(5, 22)[1] == static_cast<std::uint8_t>(22 * 13));
  // Atomic write: no temporary file is left beside it.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir / "sub")) {
    (void)entry;
    ++files;
  }
  CHECK(files == 1);
  fs::remove_all(dir);
}

TEST_CASE("PNG bytes are a function of the pixels", "[render][png]") {
  const Image image = gradient(64, 48);
  const std::string a = uavrhc::encode_png(image);
  const std::string b = uavrhc::encode_png(image);
  CHECK(a == b);
  REQUIRE(a.size() > 8);
  CHECK(a.substr(1, 3) == "PNG");
  // No tIME (or text) chunk that would make bytes depend on the clock.
  CHECK(a.find("tIME") == std::string::npos);
  CHECK(a.find("tEXt") == std::string::npos);
}

TEST_CASE("PNG errors name the file or the problem", "[render][png]") {
  const fs::path dir = fresh_dir("png_err");
  fs::create_directories(dir);
  const fs::path bogus = dir / "not_a.png";
  std::ofstream(bogus) << "hello";
  REQUIRE_THROWS_WITH(uavrhc::read_png(bogus), Catch::Contains("not_a.png"));
  REQUIRE_THROWS_WITH(uavrhc::read_png(dir / "missing.png"), Catch::Contains("missing.png"));
  Image bad{4, 4, std::vector<std::uint8_t>(10)};
  REQUIRE_THROWS_WITH(uavrhc::encode_png(bad), Catch::Contains("width * height * 4"));
  fs::remove_all(dir);
}
