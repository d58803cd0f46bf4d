// Internal (not installed): the mesh reader's reply (world/internal/mesh_reader_main.cpp) as
// bytes, from the reader process to import_mesh. Little-endian, this machine's layout: both
// ends are the same build.
#pragma once

#include <stdexcept>
#include <string>

#include "world/internal/mesh_parts.h"

namespace uavrhc::internal {

/// Bytes that are not a whole reply (cut short, counts past the end, trailing bytes).
struct MeshWireError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The parts of a file the reader read (`applied_unit`, `declares_unit` are not sent: the
/// reading side knows them from the file).
std::string encode_mesh_parts(const MeshFileContent& content);
/// A file the reader refused (assimp's own error text).
std::string encode_mesh_refusal(const std::string& message);

/// The reply's parts; a refusal sets `refusal` and returns no part.
/// @throws MeshWireError on bytes that are not a whole reply
MeshFileContent decode_mesh_reply(const std::string& bytes, std::string* refusal);

}  // namespace uavrhc::internal
