#include "planner/internal/json_field.h"

#include <cmath>
#include <cstdint>
#include <utility>

#include "world/error.h"

namespace uavrhc::internal {

using nlohmann::json;

std::string show(const json& value) {
  std::string text = value.dump();
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  return text;
}

JsonField::JsonField(const json& value, const std::string* file, std::string pointer,
                     std::string_view missing)
    : value_(value), file_(file), pointer_(std::move(pointer)), missing_(missing) {}

JsonField JsonField::child(const json& value, const std::string& key) const {
  return JsonField(value, file_, pointer_ + "/" + key, missing_);
}

void JsonField::fail(const std::string& what) const {
  throw Error(fmt::format("{}: {}: {}", *file_, pointer_.empty() ? "/" : pointer_, what));
}

void JsonField::expected(const std::string& what) const {
  fail(fmt::format("expected {}, got {}", what, show(value_)));
}

JsonField JsonField::object() const {
  if (!value_.is_object()) expected("an object");
  return *this;
}

bool JsonField::has(const std::string& key) {
  known_.insert(key);
  if (!value_.contains(key)) return false;
  // Null used to mean the default silently.
  if (value_.at(key).is_null()) {
    child(value_.at(key), key).fail("null is not a value here (omit the field for its default)");
  }
  return true;
}

JsonField JsonField::at(const std::string& key) {
  known_.insert(key);
  if (!value_.contains(key)) child(value_, key).fail(std::string(missing_));
  return child(value_.at(key), key);
}

JsonField JsonField::element(std::size_t i) const {
  return JsonField(value_.at(i), file_, fmt::format("{}/{}", pointer_, i), missing_);
}

void JsonField::finish() const {
  for (const auto& item : value_.items()) {
    if (known_.count(item.key()) == 0) {
      std::string allowed;
      for (const auto& k : known_) allowed += (allowed.empty() ? "" : ", ") + k;
      child(item.value(), item.key())
          .fail(fmt::format("unknown field (allowed here: {})", allowed));
    }
  }
}

bool JsonField::boolean() const {
  if (!value_.is_boolean()) expected("true or false");
  return value_.get<bool>();
}

std::string JsonField::string(std::size_t max_length) const {
  if (!value_.is_string()) expected("a string");
  const std::string& s = value_.get_ref<const std::string&>();
  if (s.size() > max_length) {
    fail(fmt::format("expected a string of at most {} characters, got {}", max_length, s.size()));
  }
  return s;
}

std::string JsonField::non_empty_string(std::size_t max_length) const {
  if (!value_.is_string() || value_.get_ref<const std::string&>().empty()) {
    expected("a non-empty string");
  }
  return string(max_length);
}

long long JsonField::integer(long long lo, long long hi) const {
  const std::string what = fmt::format("an integer in [{}, {}]", lo, hi);
  if (!value_.is_number()) expected(what);
  const double x = value_.get<double>();
  if (!(x >= static_cast<double>(lo) && x <= static_cast<double>(hi)) || std::floor(x) != x) {
    expected(what);
  }
  // Exact past 2^53, where the double is not.
  return value_.is_number_unsigned() ? static_cast<long long>(value_.get<std::uint64_t>())
                                     : value_.get<long long>();
}

double JsonField::number(double lo, double hi, bool open_lo) const {
  const std::string what = fmt::format("a number in {}{:g}, {:g}]", open_lo ? "(" : "[", lo, hi);
  if (!value_.is_number()) expected(what);
  const double x = value_.get<double>();
  if (!(open_lo ? x > lo : x >= lo) || !(x <= hi)) expected(what);
  return x;
}

double JsonField::positive() const {
  if (!value_.is_number() || !(value_.get<double>() > 0) || !std::isfinite(value_.get<double>())) {
    expected("a positive number");
  }
  return value_.get<double>();
}

Eigen::Vector3d JsonField::vec3(double limit) const {
  if (!value_.is_array() || value_.size() != 3) expected("an array of 3 numbers [x, y, z]");
  Eigen::Vector3d v;
  for (std::size_t i = 0; i < 3; ++i) v[static_cast<int>(i)] = element(i).number(-limit, limit);
  return v;
}

}  // namespace uavrhc::internal
