#pragma once
// Whole numbers read from JSON files. nlohmann's get<int>() turns a float into an int with a plain
// cast, undefined behaviour when the value does not fit ("version": 1e100 in a hostile file), and
// silently wraps an integer that does not fit ("scenes": 4294967297 read as 1). These refuse
// both with json::out_of_range, which every reader already reports with the file's name.
#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

namespace xg {

// `v` as the integer type T (a float only when it is whole: 2.0, not 2.5). Throws
// json::out_of_range when the value is not finite, not whole or outside T's range,
// json::type_error when it is not a number.
template <typename T>
T json_int(const nlohmann::json& v) {
  static_assert(std::is_integral_v<T> && !std::is_same_v<T, bool>);
  using Limits = std::numeric_limits<T>;
  bool fits = true;
  if (v.is_number_float()) {
    const double d = v.get<double>();
    const double top = std::ldexp(1.0, Limits::digits);  // 2^31 for int: the first too large
    fits = std::isfinite(d) && d > (std::is_signed_v<T> ? -top - 1 : -1.0) && d < top &&
           d == std::floor(d);
  } else if (v.is_number_unsigned()) {
    fits = v.get<uint64_t>() <= uint64_t(Limits::max());
  } else if (v.is_number_integer()) {
    const int64_t i = v.get<int64_t>();
    fits = i >= 0 ? uint64_t(i) <= uint64_t(Limits::max())
                  : std::is_signed_v<T> && i >= int64_t(Limits::lowest());
  }
  if (!fits)
    throw nlohmann::json::out_of_range::create(
        406, "number " + v.dump() + " is not a whole number that fits here", &v);
  return v.get<T>();
}

// obj.value(key, fallback) for an integer type: json_int of obj[key] when obj has the key.
template <typename T>
T json_int_or(const nlohmann::json& obj, const char* key, T fallback) {
  if (!obj.is_object() || !obj.contains(key)) return obj.value(key, fallback);
  return json_int<T>(obj.at(key));
}

}  // namespace xg
