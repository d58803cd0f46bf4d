// Internal (not installed): limits applied to JSON text before nlohmann parses it.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace uavrhc::internal {

/// Deepest nesting of arrays and objects accepted in a scene or glTF file.
constexpr int kMaxJsonDepth = 64;

/// Scans `text` once (strings skipped) and throws Error("<file>: ...") when arrays and objects
/// nest deeper than `max_depth`, naming the line. Runs before the JSON library, whose parser,
/// destructor and error messages recurse per level (100,000 '[' crashed it).
void check_json_depth(std::string_view text, const std::string& file,
                      int max_depth = kMaxJsonDepth);

}  // namespace uavrhc::internal
