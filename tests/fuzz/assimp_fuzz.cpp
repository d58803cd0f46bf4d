// libFuzzer harness: mesh loading through assimp and import_mesh (the format pre-checks, the
// mesh reader's reply, NaN and range checks, names, welding, splitting). The first byte picks
// the format (OBJ, STL, PLY, COLLADA), the rest is the file, written to a per-process
// temporary file. Any exception other than uavrhc::Error is a finding. assimp itself runs in
// the mesh reader process (world/internal/mesh_reader_main.cpp): a file that crashes it ends
// that process and is an Error here, as it is for a user; what this harness finds is ours.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "planner/scene.h"
#include "world/error.h"
#include "world/mesh_import.h"

// The mesh reader's limit below libFuzzer's -timeout=1: an input that hangs assimp is an Error
// after 0.5 s (as it is for a user after the default limit), not a timeout of this harness.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  ::setenv("UAVRHC_MESH_READER_TIMEOUT_S", "0.5", 1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* kExtensions[] = {".obj", ".stl", ".ply", ".dae"};
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() /
      ("uavrhc_assimp_fuzz_" + std::to_string(::getpid()) + kExtensions[data[0] % 4]);
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  }
  uavrhc::MeshSource source;
  source.path = path;
  source.split = (data[0] / 4) % 3 == 0   ? uavrhc::SplitMode::kMesh
                 : (data[0] / 4) % 3 == 1 ? uavrhc::SplitMode::kNode
                                          : uavrhc::SplitMode::kComponent;
  try {
    uavrhc::import_mesh(source, nullptr);
  } catch (const uavrhc::Error&) {
  }
  std::error_code ec;
  std::filesystem::remove(path, ec);
  return 0;
}
