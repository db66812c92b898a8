// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file Strict YAML reading at the edge: every error names the file, the full key path, the
/// offending value and its line; keys nobody reads are errors too (a typo never silently
/// falls back to a default), and so is a key given twice in one mapping (yaml-cpp keeps
/// both; a lookup would silently take the first). Set-up code only: it allocates and throws
/// ConfigError.

#include "mobidock/config/range.hpp"

#include <yaml-cpp/yaml.h>

#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace mobidock::config {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Reads one YAML mapping. Children share the record of which keys were read.
class MapReader {
 public:
  /// Documents nest at most this deep and hold at most kMaxNodes nodes (aliases counted at
  /// each use): a bound on the checks' work for any input.
  static constexpr int kMaxDepth = 32;
  static constexpr int kMaxNodes = 100000;

  /// Parses `file`; throws ConfigError naming the file and line on syntax errors, on a key
  /// given twice in one mapping (naming the key path and both lines) and on a key that is
  /// not a plain value.
  static MapReader fromFile(const std::string& file);
  /// Parses YAML text; `source` names it in errors.
  static MapReader fromString(const std::string& text, const std::string& source);

  bool has(const std::string& key) const;

  /// Reads key into `out` if present (keeps the default otherwise). Numbers must be finite.
  void read(const std::string& key, double& out) const;
  void read(const std::string& key, int& out) const;
  void read(const std::string& key, bool& out) const;
  void read(const std::string& key, std::string& out) const;
  /// A list of integers ([3, 5] or a block list; [] for none); each element as read(int).
  void read(const std::string& key, std::vector<int>& out) const;
  /// As read(double), and the value must lie in `range` (the error names the key and line).
  void read(const std::string& key, double& out, const Range& range) const;
  /// As read(), but the key must be present.
  template <typename T>
  void require(const std::string& key, T& out) const {
    if (!has(key)) fail(key, "is required but missing");
    read(key, out);
  }

  /// A nested mapping; throws if absent or not a mapping.
  MapReader child(const std::string& key) const;
  std::optional<MapReader> optionalChild(const std::string& key) const;
  /// A sequence of mappings.
  std::vector<MapReader> sequence(const std::string& key) const;

  /// Throws if any key of this mapping (recursively, of children created from it) was not read.
  void finish() const;

  /// "file: key 'a.b' <what>" with the line of the key's value when known.
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;
  /// " (line N)" for the key at the full path `key_path` (as "a.b[2].c"), "" if absent.
  std::string lineOfPath(const std::string& key_path) const;
  const std::string& path() const { return path_; }
  const std::string& source() const { return *source_; }

 private:
  MapReader(YAML::Node node, std::string path, std::shared_ptr<const std::string> source,
            std::shared_ptr<std::set<std::string>> consumed);
  std::string keyPath(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  YAML::Node scalar(const std::string& key) const;
  void collectUnread(const YAML::Node& node, const std::string& path, std::string& first) const;

  YAML::Node node_;
  std::string path_;
  std::shared_ptr<const std::string> source_;
  std::shared_ptr<std::set<std::string>> consumed_;
};

}  // namespace mobidock::config
