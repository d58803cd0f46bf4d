#pragma once

#include <filesystem>
#include <string_view>

namespace uavrhc {

/// Writes `contents` to `file` atomically: a temporary file beside it, then a rename, so a
/// reader never sees half a file. Creates missing parent folders.
/// @throws Error naming the file when it cannot be written.
void write_file_atomically(const std::filesystem::path& file, std::string_view contents);

/// Reads a whole file. @throws Error naming the file when it cannot be read.
std::string read_file(const std::filesystem::path& file);

}  // namespace uavrhc
