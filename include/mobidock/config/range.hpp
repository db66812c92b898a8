// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file A parameter's physical range, stated once as data (PX4's parameter schema gives
/// min, max and unit per parameter), and the one check every validate() uses with it.
/// Set-up code only: the message is built on failure.

#include "mobidock/status.hpp"

#include <cmath>
#include <initializer_list>
#include <string>

namespace mobidock::config {

struct Range {
  double lo = 0.0;
  double hi = 0.0;
  const char* unit = "";  ///< printed after the interval ("" for dimensionless)
  bool lo_open = false;   ///< (lo, ...: lo itself excluded
  bool hi_open = false;   ///< ..., hi): hi itself excluded

  /// [lo, hi]
  static constexpr Range closed(double lo, double hi, const char* unit) { return {lo, hi, unit, false, false}; }
  /// (lo, hi]: e.g. a rate or a time step, which must be positive
  static constexpr Range aboveLow(double lo, double hi, const char* unit) { return {lo, hi, unit, true, false}; }
  /// [lo, hi): e.g. a probability that must stay below 1
  static constexpr Range belowHigh(double lo, double hi, const char* unit) { return {lo, hi, unit, false, true}; }

  /// False for NaN and the infinities.
  bool contains(double v) const {
    return std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  std::string str() const;
};

/// Numbers in messages: 6 significant digits (status.hpp), the same for the core and the edge.
using mobidock::formatNumber;

inline std::string Range::str() const {
  std::string s = std::string(lo_open ? "(" : "[") + formatNumber(lo) + ", " + formatNumber(hi) + (hi_open ? ")" : "]");
  if (unit[0] != '\0') s += std::string(" ") + unit;
  return s;
}

/// ok if `value` lies in `r`; otherwise "<key> must be in (0, 1000] Hz, got 1e-300".
/// `key` is the full key path as the YAML spells it (degrees where the YAML has degrees).
[[nodiscard]] inline Status requireRange(const std::string& key, double value, const Range& r) {
  if (r.contains(value)) return Status::ok();
  return Status::invalid(key + " must be in " + r.str() + ", got " + formatNumber(value));
}

/// One row of a validation table: a key as the YAML spells it (degrees where the key says
/// deg), its value in that unit, and its range.
struct RangeCheck {
  const char* key;
  double value;
  Range range;
};

/// The first row whose value is outside its range, as requireRange reports it; `prefix` goes
/// before every key ("sensors.").
[[nodiscard]] inline Status requireRanges(std::initializer_list<RangeCheck> rows, const std::string& prefix = "") {
  for (const RangeCheck& r : rows) {
    if (Status s = requireRange(prefix + r.key, r.value, r.range); !s) return s;
  }
  return Status::ok();
}

}  // namespace mobidock::config
