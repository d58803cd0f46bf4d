// Internal (not installed): the one strict reader of JSON fields, for the files a user writes (a
// scene, a sweep spec) and those the program reads back (runs.json, a run's outcome.json and
// summary.json). Every message names the file, the JSON pointer and what was expected.
#pragma once

#include <fmt/format.h>

#include <Eigen/Core>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "world/enum_names.h"

namespace uavrhc::internal {

/// Most values a list read by JsonField::axis() holds (a grid axis of a sweep spec).
constexpr std::size_t kMaxAxisValues = 1000;

/// Longest string JsonField::string() accepts unless its reader says otherwise.
constexpr std::size_t kMaxStringLength = 4096;

/// What JsonField::at() says of a required field that is absent, unless the file's reader words
/// it otherwise.
constexpr std::string_view kMissingRequired = "missing (required)";

/// A value for a message: its JSON text, cut at 60 characters.
std::string show(const nlohmann::json& value);

/// A strict view of one JSON value of a file: every error (an Error) names the file and the JSON
/// pointer, and finish() rejects the fields of an object that were not asked about (catches
/// typos). It refers to the value and the file name: both outlive it. Copyable (a copy keeps the
/// fields asked about so far).
///
/// @code
///   const std::string file = "scene.json";
///   JsonField top(root, &file, "");
///   top.object();
///   if (top.has("dt")) dt = top.at("dt").number(1e-3, 100);  // "scene.json: /dt: expected ..."
///   top.finish();
/// @endcode
class JsonField {
 public:
  /// `file` names the file in messages; `missing` (a string that outlives the field, such as a
  /// literal) is what at() says of an absent field, in this field and its children.
  JsonField(const nlohmann::json& value, const std::string* file, std::string pointer,
            std::string_view missing = kMissingRequired);

  /// @throws Error "<file>: <pointer>: <what>".
  [[noreturn]] void fail(const std::string& what) const;
  /// @throws Error "<file>: <pointer>: expected <what>, got <the value>".
  [[noreturn]] void expected(const std::string& what) const;

  const nlohmann::json& value() const { return value_; }
  const std::string& pointer() const { return pointer_; }

  /// This value, checked to be an object.
  JsonField object() const;
  /// Whether the optional field `key` is present (its absence gives the default); null is an
  /// error, never the default.
  bool has(const std::string& key);
  /// The required field `key`.
  JsonField at(const std::string& key);
  /// Element `i` of this array. @pre value() is an array of more than `i` elements.
  JsonField element(std::size_t i) const;
  /// Rejects the fields of this object that has() and at() were not asked about.
  void finish() const;

  bool boolean() const;
  /// Any string, empty included, of at most `max_length` characters.
  std::string string(std::size_t max_length = kMaxStringLength) const;
  /// A string of 1 to `max_length` characters.
  std::string non_empty_string(std::size_t max_length = kMaxStringLength) const;
  /// An integer in [lo, hi] (1.0 counts as one; 1.5 and "1" do not).
  long long integer(long long lo, long long hi) const;
  /// A number in [lo, hi], or (lo, hi] with `open_lo` (so never NaN or infinite).
  double number(double lo, double hi, bool open_lo = false) const;
  /// A finite number > 0.
  double positive() const;
  /// [x, y, z], each in [-limit, limit].
  Eigen::Vector3d vec3(double limit) const;

  /// One of the enum's names (its table beside the enum).
  template <typename Enum, std::size_t N>
  Enum choice(const EnumName<Enum> (&table)[N]) const {
    if (value_.is_string()) {
      if (const auto e = value_named(table, value_.get<std::string>())) return *e;
    }
    expected("one of " + quoted_names(table));
  }

  /// A value or a non-empty list of at most kMaxAxisValues values (a grid axis), each checked
  /// by `one`.
  template <typename F>
  auto axis(F one) const -> std::vector<decltype(one(*this))> {
    std::vector<decltype(one(*this))> out;
    if (!value_.is_array()) {
      out.push_back(one(*this));
      return out;
    }
    if (value_.empty()) expected("a value or a non-empty list of values");
    if (value_.size() > kMaxAxisValues) fail(fmt::format("more than {} values", kMaxAxisValues));
    for (std::size_t i = 0; i < value_.size(); ++i) out.push_back(one(element(i)));
    return out;
  }

 private:
  JsonField child(const nlohmann::json& value, const std::string& key) const;

  const nlohmann::json& value_;
  const std::string* file_;
  std::string pointer_;
  std::string_view missing_;
  std::set<std::string> known_;
};

}  // namespace uavrhc::internal
