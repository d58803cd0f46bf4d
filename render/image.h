#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace uavrhc {

/// An 8-bit RGBA image, rows top first (row 0 is the top row, as in PNG).
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;  ///< width * height * 4 bytes

  /// The pixel at column x, row y (row 0 at the top). @pre 0 <= x < width, 0 <= y < height.
  const std::uint8_t* pixel(int x, int y) const {
    return rgba.data() + (static_cast<std::size_t>(y) * width + x) * 4;
  }
};

/// Encodes an image as PNG bytes. Deterministic: no time or text chunks, so the same image
/// always gives the same bytes. @throws Error when the image is malformed or libpng fails.
std::string encode_png(const Image& image);

/// Writes an image as a PNG file atomically (temporary file, then rename); creates missing
/// parent folders. @throws Error naming the file when it cannot be written.
void write_png(const std::filesystem::path& file, const Image& image);

/// Reads a PNG file into RGBA. @throws Error naming the file when it is missing or not a PNG.
Image read_png(const std::filesystem::path& file);

}  // namespace uavrhc
