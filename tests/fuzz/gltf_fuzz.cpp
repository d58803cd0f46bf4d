// libFuzzer harness: the glTF reader (validation, then decoding when it reads the file itself).
// Buffer files are refused (data: URIs and GLB chunks are read). Any exception other than
// uavrhc::Error is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "world/error.h"
#include "world/internal/gltf_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    const auto file = uavrhc::internal::GltfFile::from_bytes(std::move(bytes), "fuzz.gltf", false);
    if (file.route() == uavrhc::internal::GltfRoute::kOwnReader) file.read_parts();
  } catch (const uavrhc::Error&) {
  }
  return 0;
}
