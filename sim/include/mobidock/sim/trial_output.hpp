// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file Trial outputs: the CSV time series (TrialRecorder, an observer for Trial::run) and
/// the JSON summary. Column and key meanings: docs/trials.md.

#include "mobidock/io/result_writer.hpp"
#include "mobidock/sim/trial.hpp"

#include <string>

namespace mobidock::sim {

class TrialRecorder {
 public:
  /// Opens `csv_path`; records a row every log_dt_s of simulated time (and the last sample).
  Status open(const std::string& csv_path, double log_dt_s);
  void record(const TrialSample& s, bool last = false);
  Status close();
  const Status& status() const { return status_; }

 private:
  io::CsvWriter csv_;
  double log_dt_ = 0.1, next_ = 0.0;
  Status status_;
  std::vector<double> row_;
};

/// summary.json content. `wall_s` is measured by the caller (the trial reads no clock).
io::JsonSummary summaryJson(const TrialResult& r, double wall_s);

/// One line for humans: outcome, errors, times.
std::string oneLine(const TrialResult& r, double wall_s);

}  // namespace mobidock::sim
