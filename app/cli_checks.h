// Strict CLI11 validators shared by uavrhc and uavrhc-ompl: CLI::Range lets NaN through and
// CLI11 2.1 converts "-1" into an unsigned option as 2^64 - 1 and 2^64 into the largest value,
// both silently.
#pragma once

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdint>
#include <exception>
#include <string>

namespace uavrhc::app {

/// A number (the whole text, as std::stod reads it) in [lo, hi]; NaN is never inside.
inline CLI::Validator number_in(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        std::size_t used = 0;
        double x = 0;
        try {
          x = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != text.size() || !(x >= lo && x <= hi)) {
          return fmt::format("expected a number in [{:g}, {:g}], got '{}'", lo, hi, text);
        }
        return {};
      },
      fmt::format("in [{:g}, {:g}]", lo, hi));
}

/// Decimal digits only (no sign, no blank, at most 20 of them), a value in [lo, hi]; passes the
/// text on without leading zeros. Use with Option::transform() (check() drops the change).
inline CLI::Validator unsigned_in(std::uint64_t lo, std::uint64_t hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        const std::string what =
            fmt::format("expected an integer in [{}, {}] (digits only), got '{}'", lo, hi, text);
        if (text.empty() || text.size() > 20 ||
            text.find_first_not_of("0123456789") != std::string::npos) {
          return what;
        }
        // 20 digits can pass 2^64 - 1: compare by length, then as text, before converting.
        const std::string max = std::to_string(hi);
        const std::string digits =
            text.substr(std::min(text.find_first_not_of('0'), text.size() - 1));
        if (digits.size() > max.size() || (digits.size() == max.size() && digits > max))
          return what;
        if (std::stoull(digits) < lo) return what;
        text = digits;  // CLI11 converts with base 0: "010" would be octal
        return {};
      },
      fmt::format("in [{}, {}]", lo, hi));
}

}  // namespace uavrhc::app
