// A strict reader of JSON fields for the app's own files (a sweep spec; read back: runs.json,
// a run's outcome.json and summary.json): the file, the JSON pointer and what was expected in
// every message.
#pragma once

#include <fmt/format.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "world/error.h"

namespace uavrhc::app::internal {

using nlohmann::json;

/// Most values a grid axis (a list in a sweep spec) holds.
constexpr std::size_t kMaxAxisValues = 1000;

/// A value for a message: its JSON text, cut at 60 characters.
inline std::string show(const json& v) {
  std::string t = v.dump();
  return t.size() > 60 ? t.substr(0, 57) + "..." : t;
}

/// A strict view of one JSON value of a file (a sweep spec, a plan, a run's outcome): every
/// error names the file and the JSON pointer, and finish() rejects fields that were not asked
/// about.
class Field {
 public:
  Field(const json& v, const std::string* file, std::string pointer)
      : v_(v), file_(file), pointer_(std::move(pointer)) {}
  [[noreturn]] void fail(const std::string& what) const {
    throw Error(fmt::format("{}: {}: {}", *file_, pointer_.empty() ? "/" : pointer_, what));
  }
  [[noreturn]] void expected(const std::string& what) const {
    fail(fmt::format("expected {}, got {}", what, show(v_)));
  }
  const json& value() const { return v_; }
  const std::string& pointer() const { return pointer_; }
  Field object() const {
    if (!v_.is_object()) expected("an object");
    return *this;
  }
  bool has(const std::string& key) {
    known_.insert(key);
    if (!v_.contains(key)) return false;
    if (v_.at(key).is_null()) at(key).fail("null is not a value here (omit the field)");
    return true;
  }
  Field at(const std::string& key) {
    known_.insert(key);
    if (!v_.contains(key)) Field(v_, file_, pointer_ + "/" + key).fail("missing (required)");
    return Field(v_.at(key), file_, pointer_ + "/" + key);
  }
  Field element(std::size_t i) const {
    return Field(v_.at(i), file_, fmt::format("{}/{}", pointer_, i));
  }
  void finish() const {
    for (const auto& item : v_.items()) {
      if (known_.count(item.key()) == 0) {
        std::string allowed;
        for (const auto& k : known_) allowed += (allowed.empty() ? "" : ", ") + k;
        Field(item.value(), file_, pointer_ + "/" + item.key())
            .fail(fmt::format("unknown field (allowed here: {})", allowed));
      }
    }
  }
  bool boolean() const {
    if (!v_.is_boolean()) expected("true or false");
    return v_.get<bool>();
  }
  std::string string() const {
    if (!v_.is_string() || v_.get<std::string>().empty()) expected("a non-empty string");
    if (v_.get<std::string>().size() > 4096) fail("a string longer than 4096 characters");
    return v_.get<std::string>();
  }
  long long integer(long long lo, long long hi) const {
    const std::string what = fmt::format("an integer in [{}, {}]", lo, hi);
    if (!v_.is_number()) expected(what);
    const double x = v_.get<double>();
    if (!(x >= static_cast<double>(lo) && x <= static_cast<double>(hi)) || std::floor(x) != x) {
      expected(what);
    }
    return v_.is_number_unsigned() ? static_cast<long long>(v_.get<std::uint64_t>())
                                   : v_.get<long long>();
  }
  double number(double lo, double hi, bool open_lo = false) const {
    const std::string what = fmt::format("a number in {}{:g}, {:g}]", open_lo ? "(" : "[", lo, hi);
    if (!v_.is_number()) expected(what);
    const double x = v_.get<double>();
    if (!(open_lo ? x > lo : x >= lo) || !(x <= hi)) expected(what);
    return x;
  }
  /// A value or a list of values (a grid axis), each checked by `one`.
  template <typename F>
  auto axis(F one) const -> std::vector<decltype(one(*this))> {
    std::vector<decltype(one(*this))> out;
    if (!v_.is_array()) {
      out.push_back(one(*this));
      return out;
    }
    if (v_.empty()) expected("a value or a non-empty list of values");
    if (v_.size() > kMaxAxisValues) fail(fmt::format("more than {} values", kMaxAxisValues));
    for (std::size_t i = 0; i < v_.size(); ++i) out.push_back(one(element(i)));
    return out;
  }

 private:
  const json& v_;
  const std::string* file_;
  std::string pointer_;
  std::set<std::string> known_;
};

}  // namespace uavrhc::app::internal
