// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <cstdio>
#include <string>
#include <utility>

namespace mobidock {

/// Outcome of a set-up call (configure, load, transition). Set-up may allocate, so the
/// message is a std::string; real-time steps report plain enums instead.
enum class StatusCode { kOk, kInvalidArgument, kIllegalTransition, kNotConfigured, kIoError };

class Status {
 public:
  Status() = default;
  static Status ok() { return Status(); }
  static Status invalid(std::string message) {
    return Status(StatusCode::kInvalidArgument, std::move(message));
  }
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  bool isOk() const { return code_ == StatusCode::kOk; }
  explicit operator bool() const { return isOk(); }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

/// A number for a message: 6 significant digits ("1e-300", "-0.5", "1.79769e+308"), never the
/// 300 digits std::to_string's fixed-point form gives near 1e308.
inline std::string formatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace mobidock
