#include "world/internal/json_limits.h"

#include <fmt/format.h>

#include "world/error.h"

namespace uavrhc::internal {

void check_json_depth(std::string_view text, const std::string& file, int max_depth) {
  int depth = 0;
  int line = 1;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') ++line;
    if (in_string) {
      if (c == '\\') {
        ++i;  // the escaped character cannot end the string
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) {
        throw Error(fmt::format("{}: line {}: arrays and objects nest deeper than {} levels", file,
                                line, max_depth));
      }
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

}  // namespace uavrhc::internal
