// Internal (not installed): the glTF 2.0 reader of import_mesh.
//
// assimp 5.2's glTF importer copies a primitive's whole POSITION accessor into its aiMesh. The
// Dutch tiles share one vertex accessor among all meshes, so Den Haag becomes 1,991 x 22,997 =
// 45.8 million vertices (560 MB). This reader takes only the referenced vertices (tens of
// milliseconds). It validates the whole file in one pass before anything is decoded, the way
// cgltf's cgltf_validate does: every index against its array, every accessor against its buffer
// view and buffer (overflow-safe), the byteStride rules, the node graph (each node one parent at
// most, no cycle, depth limited, visited once). Valid files with features it does not decode
// (sparse or quantised accessors, extensionsRequired, primitive extensions such as Draco) are
// routed to assimp; invalid files are errors naming the file and the JSON pointer.
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "world/internal/mesh_parts.h"

namespace uavrhc::internal {

/// Which reader decodes a validated glTF file.
enum class GltfRoute {
  kOwnReader,  ///< read_parts() decodes it
  kAssimp,     ///< valid, but uses a feature decoded only by assimp (route_reason() says which)
};

/// Deepest node hierarchy accepted (root = depth 0).
constexpr int kMaxGltfNodeDepth = 1024;

/// A glTF 2.0 file (.gltf with external or data: buffers, or .glb), parsed and validated.
class GltfFile {
 public:
  /// Reads and validates `path` and its buffer files.
  /// @throws Error "<path>: <JSON pointer>: <what was expected>" for an invalid file.
  static GltfFile open(const std::filesystem::path& path);
  /// The same from bytes in memory (fuzzing): `name` labels messages; buffer files are
  /// resolved beside `name` only when `allow_buffer_files`, else they are an error.
  static GltfFile from_bytes(std::string bytes, const std::filesystem::path& name,
                             bool allow_buffer_files);

  GltfFile(GltfFile&&) noexcept;
  GltfFile& operator=(GltfFile&&) noexcept;
  ~GltfFile();

  GltfRoute route() const;
  const std::string& route_reason() const;  ///< empty for kOwnReader
  /// Decodes the default scene's meshes (route() must be kOwnReader).
  /// @throws Error for an index past its POSITION accessor.
  MeshFileContent read_parts() const;

 private:
  struct Impl;
  explicit GltfFile(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace uavrhc::internal
