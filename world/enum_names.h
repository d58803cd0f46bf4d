#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace uavrhc {

/// One enum's names: a table of (value, name) pairs, defined once beside the enum and used both
/// to print a value (to_string()) and to read one (the scene parser, the command line).
template <typename Enum>
using EnumName = std::pair<Enum, const char*>;

/// The name of `value` in `table` ("?" for a value the table lacks).
template <typename Enum, std::size_t N>
std::string name_of(const EnumName<Enum> (&table)[N], Enum value) {
  for (const auto& [e, name] : table) {
    if (e == value) return name;
  }
  return "?";
}

/// The value named `name` in `table`, if any.
template <typename Enum, std::size_t N>
std::optional<Enum> value_named(const EnumName<Enum> (&table)[N], std::string_view name) {
  for (const auto& [e, n] : table) {
    if (name == n) return e;
  }
  return std::nullopt;
}

/// The table's names quoted and joined: "\"a\", \"b\"" (for error messages).
template <typename Enum, std::size_t N>
std::string quoted_names(const EnumName<Enum> (&table)[N]) {
  std::string out;
  for (const auto& entry : table) {
    out += (out.empty() ? "\"" : ", \"") + std::string(entry.second) + "\"";
  }
  return out;
}

}  // namespace uavrhc
