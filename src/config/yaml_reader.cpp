// SPDX-License-Identifier: Apache-2.0
#include "mobidock/config/yaml_reader.hpp"

#include "mobidock/io/text_file.hpp"

#include <cmath>

namespace mobidock::config {

namespace {
std::string lineOf(const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return m.line >= 0 ? " (line " + std::to_string(m.line + 1) + ")" : "";
}
}  // namespace

MapReader::MapReader(YAML::Node node, std::string path, std::shared_ptr<const std::string> source,
                     std::shared_ptr<std::set<std::string>> consumed)
    : node_(std::move(node)), path_(std::move(path)), source_(std::move(source)), consumed_(std::move(consumed)) {}

MapReader MapReader::fromString(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source + ": malformed YAML at line " + std::to_string(e.mark.line + 1) + ", column " +
                      std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) throw ConfigError(source + ": the top level must be a mapping of keys to values");
  return MapReader(root, "", std::make_shared<const std::string>(source), std::make_shared<std::set<std::string>>());
}

MapReader MapReader::fromFile(const std::string& file) {
  const std::optional<std::string> text = io::readTextFile(file);
  if (!text) throw ConfigError(file + ": cannot open file");
  return fromString(*text, file);
}

void MapReader::fail(const std::string& key, const std::string& what) const {
  std::string line;
  if (node_.IsMap() && node_[key]) line = lineOf(node_[key]);
  throw ConfigError(*source_ + ": key '" + keyPath(key) + "' " + what + line);
}

bool MapReader::has(const std::string& key) const { return static_cast<bool>(node_[key]); }

YAML::Node MapReader::scalar(const std::string& key) const {
  YAML::Node n = node_[key];
  consumed_->insert(keyPath(key));
  if (!n.IsScalar()) fail(key, "must be a single value, not a list or mapping");
  return n;
}

void MapReader::read(const std::string& key, double& out) const {
  if (!has(key)) return;
  const YAML::Node n = scalar(key);
  double v = 0.0;
  if (!YAML::convert<double>::decode(n, v)) fail(key, "= '" + n.Scalar() + "': expected a number");
  if (!std::isfinite(v)) fail(key, "= '" + n.Scalar() + "': must be a finite number");
  out = v;
}

void MapReader::read(const std::string& key, int& out) const {
  if (!has(key)) return;
  const YAML::Node n = scalar(key);
  int v = 0;
  if (!YAML::convert<int>::decode(n, v)) fail(key, "= '" + n.Scalar() + "': expected an integer");
  out = v;
}

void MapReader::read(const std::string& key, bool& out) const {
  if (!has(key)) return;
  const YAML::Node n = scalar(key);
  bool v = false;
  if (!YAML::convert<bool>::decode(n, v)) fail(key, "= '" + n.Scalar() + "': expected true or false");
  out = v;
}

void MapReader::read(const std::string& key, std::string& out) const {
  if (!has(key)) return;
  out = scalar(key).Scalar();
}

MapReader MapReader::child(const std::string& key) const {
  if (!has(key)) fail(key, "is required but missing");
  YAML::Node n = node_[key];
  consumed_->insert(keyPath(key));
  if (!n.IsMap()) fail(key, "must be a mapping of keys to values");
  return MapReader(n, keyPath(key), source_, consumed_);
}

std::optional<MapReader> MapReader::optionalChild(const std::string& key) const {
  if (!has(key)) return std::nullopt;
  return child(key);
}

std::vector<MapReader> MapReader::sequence(const std::string& key) const {
  if (!has(key)) fail(key, "is required but missing");
  YAML::Node n = node_[key];
  consumed_->insert(keyPath(key));
  if (!n.IsSequence()) fail(key, "must be a list");
  std::vector<MapReader> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string p = keyPath(key) + "[" + std::to_string(i) + "]";
    if (!n[i].IsMap()) throw ConfigError(*source_ + ": key '" + p + "' must be a mapping" + lineOf(n[i]));
    consumed_->insert(p);
    out.push_back(MapReader(n[i], p, source_, consumed_));
  }
  return out;
}

void MapReader::collectUnread(const YAML::Node& node, const std::string& path, std::string& first) const {
  if (!first.empty() || !node.IsMap()) return;
  for (const auto& kv : node) {
    const std::string k = kv.first.as<std::string>();
    const std::string p = path.empty() ? k : path + "." + k;
    if (consumed_->count(p) == 0) {
      first = p + "'" + lineOf(kv.first);
      return;
    }
    if (kv.second.IsMap()) collectUnread(kv.second, p, first);
    if (kv.second.IsSequence()) {
      for (std::size_t i = 0; i < kv.second.size(); ++i) collectUnread(kv.second[i], p + "[" + std::to_string(i) + "]", first);
    }
  }
}

void MapReader::finish() const {
  std::string first;
  collectUnread(node_, path_, first);
  if (!first.empty()) throw ConfigError(*source_ + ": unknown key '" + first + " (misspelt, or not used by this version)");
}

}  // namespace mobidock::config
