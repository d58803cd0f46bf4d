#include "app/names.h"

#include <fmt/format.h>

#include <cstdint>

#include "world/error.h"

namespace uavrhc::app {

std::size_t invalid_utf8_at(std::string_view text) {
  const auto byte = [&](std::size_t i) { return static_cast<std::uint8_t>(text[i]); };
  std::size_t i = 0;
  while (i < text.size()) {
    const std::uint8_t b = byte(i);
    if (b < 0x80) {
      ++i;
      continue;
    }
    // The lead byte fixes the length and the range of the first continuation byte (RFC 3629,
    // table 3-7 of Unicode: E0 and F0 exclude overlongs, ED surrogates, F4 beyond U+10FFFF).
    std::size_t length = 0;
    std::uint8_t lo = 0x80, hi = 0xbf;
    if (b >= 0xc2 && b <= 0xdf) {
      length = 2;
    } else if (b >= 0xe0 && b <= 0xef) {
      length = 3;
      if (b == 0xe0) lo = 0xa0;
      if (b == 0xed) hi = 0x9f;
    } else if (b >= 0xf0 && b <= 0xf4) {
      length = 4;
      if (b == 0xf0) lo = 0x90;
      if (b == 0xf4) hi = 0x8f;
    } else {
      return i;
    }
    if (text.size() - i < length) return i;
    if (byte(i + 1) < lo || byte(i + 1) > hi) return i;
    for (std::size_t k = 2; k < length; ++k) {
      if (byte(i + k) < 0x80 || byte(i + k) > 0xbf) return i;
    }
    i += length;
  }
  return std::string_view::npos;
}

std::string printable(std::string_view text) {
  std::string out;
  for (const char c : text) {
    const auto b = static_cast<std::uint8_t>(c);
    if (b >= 0x20 && b < 0x7f) {
      out += c;
    } else {
      out += fmt::format("\\x{:02X}", b);
    }
  }
  return out;
}

void require_utf8(std::string_view text, const std::string& where) {
  const std::size_t at = invalid_utf8_at(text);
  if (at == std::string_view::npos) return;
  throw Error(fmt::format(
      "{}: '{}' is not valid UTF-8 (byte 0x{:02X} at offset {}): names must be UTF-8, because "
      "the outputs that carry them are JSON (rename the file, or convert it with iconv)",
      where, printable(text), static_cast<std::uint8_t>(text[at]), at));
}

void require_utf8_arguments(int argc, const char* const* argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg(argv[i]);
    if (invalid_utf8_at(arg) == std::string_view::npos) continue;
    const bool after_option = i > 1 && std::string_view(argv[i - 1]).rfind("--", 0) == 0;
    require_utf8(arg, after_option ? fmt::format("{}: its value", argv[i - 1])
                                   : fmt::format("argument {} of the command line", i));
  }
}

namespace {

void require_scene_names(const Scene& scene) {
  const std::string file = scene.world.file.string();
  require_utf8(scene.world.name, fmt::format("{}: /name (or the file's stem)", file));
  for (const Building& b : scene.world.buildings) {
    require_utf8(b.name, fmt::format("{}: /buildings/{}: the name of a building read from its "
                                     "mesh file",
                                     file, b.source_index));
  }
}

}  // namespace

Scene load_named_scene(const std::filesystem::path& file) {
  Scene scene = load_scene(file);
  require_scene_names(scene);
  return scene;
}

Scene load_named_scene(const std::filesystem::path& file, const std::filesystem::path& patch_file) {
  Scene scene = load_scene(file, patch_file);
  require_scene_names(scene);
  return scene;
}

void require_workflow_path(const std::filesystem::path& path, const std::string& what,
                           bool cluster) {
  const std::string text = path.string();
  require_utf8(text, what);
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto b = static_cast<std::uint8_t>(text[i]);
    const bool control = b < 0x20 || b == 0x7f;
    const bool cluster_unsafe =
        cluster && (b >= 0x80 || std::string_view("'\"\\$`").find(text[i]) != std::string::npos);
    if (control) {
      throw Error(fmt::format(
          "{}: '{}' holds the control character 0x{:02X}: expected a folder name without control "
          "characters (the workflow's logs and commands cannot carry them)",
          what, printable(text), b));
    }
    if (cluster_unsafe) {
      throw Error(fmt::format(
          "{}: '{}' holds {}: under --slurm expected printable ASCII without ' \" \\ $ and ` "
          "(Snakemake 7.21 writes the folder into its job scripts with Python's repr(), which "
          "the shell does not read back for these); run it locally or rename the folder",
          what, printable(text),
          b >= 0x80 ? std::string("a character outside ASCII") : fmt::format("'{}'", text[i])));
    }
  }
}

}  // namespace uavrhc::app
