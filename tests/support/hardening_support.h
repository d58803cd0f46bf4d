// Helpers of the hardening tests (issues 13 and 34, tests/hardening): scratch files, a minimal
// valid glTF to break, the program run with a time limit, and the names every one of them uses.
#pragma once

#include <catch2/catch.hpp>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "shell.h"

namespace hardening {

namespace fs = std::filesystem;

/// One folder per process: ctest runs the cases of a binary in parallel.
inline const fs::path& scratch() {
  static const fs::path dir = uavrhc::test::make_scratch("uavrhc_hardening");
  return dir;
}

/// Runs `program args` in scratch(), killed after 60 s: what hung before fails its test
/// instead of hanging the suite.
inline uavrhc::test::ShellResult run_killed_after_60s(const std::string& program,
                                                      const std::string& args) {
  return uavrhc::test::shell("timeout -s KILL 60 " + program + " " + args, scratch());
}

inline fs::path write(const std::string& name, const std::string& content) {
  const fs::path path = scratch() / name;
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << content;
  return path;
}

/// A kept assimp_fuzz input (`relative` to the source tree) as the file it stands for: its first
/// byte picks the format in the harness, the rest is the file.
inline std::string fuzz_mesh_file(const std::string& relative) {
  std::ifstream in(std::string(UAVRHC_SOURCE_DIR) + "/" + relative, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return bytes.empty() ? bytes : bytes.substr(1);
}

/// The bytes of a buffer: one triangle (3 float VEC3 positions, 36 bytes) then its indices
/// (3 uint32, 12 bytes).
inline std::string triangle_buffer() {
  const float p[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const std::uint32_t i[3] = {0, 1, 2};
  std::string bytes(48, '\0');
  std::memcpy(bytes.data(), p, 36);
  std::memcpy(bytes.data() + 36, i, 12);
  return bytes;
}

/// A valid glTF 2.0 document of one triangle, its buffer in `<stem>.bin` beside it.
inline nlohmann::json triangle_gltf(const std::string& bin_name) {
  using nlohmann::json;
  json j;
  j["asset"] = {{"version", "2.0"}};
  j["buffers"] = json::array({{{"uri", bin_name}, {"byteLength", 48}}});
  j["bufferViews"] = json::array({{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 36}},
                                  {{"buffer", 0}, {"byteOffset", 36}, {"byteLength", 12}}});
  j["accessors"] =
      json::array({{{"bufferView", 0}, {"componentType", 5126}, {"type", "VEC3"}, {"count", 3}},
                   {{"bufferView", 1}, {"componentType", 5125}, {"type", "SCALAR"}, {"count", 3}}});
  j["meshes"] = json::array(
      {{{"name", "m"},
        {"primitives", json::array({{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}})}}});
  j["nodes"] = json::array({{{"name", "n"}, {"mesh", 0}}});
  j["scenes"] = json::array({{{"nodes", json::array({0})}}});
  j["scene"] = 0;
  return j;
}

/// Writes `doc` as `<name>.gltf` with `buffer` as `<name>.bin` (its first buffer's uri);
/// returns the .gltf path.
inline fs::path write_gltf(const std::string& name, nlohmann::json doc,
                           const std::string& buffer = triangle_buffer()) {
  write(name + ".bin", buffer);
  if (doc.contains("buffers") && doc["buffers"].is_array() && !doc["buffers"].empty() &&
      doc["buffers"][0].is_object()) {
    doc["buffers"][0]["uri"] = name + ".bin";
  }
  return write(name + ".gltf", doc.dump());
}

}  // namespace hardening

// The names every hardening test uses.
namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using hardening::scratch;
using hardening::write;
using nlohmann::json;
