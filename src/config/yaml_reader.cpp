// SPDX-License-Identifier: Apache-2.0
#include "mobidock/config/yaml_reader.hpp"

#include "mobidock/io/text_file.hpp"

#include <cmath>
#include <cstdlib>
#include <initializer_list>

namespace mobidock::config {

namespace {
std::string lineOf(const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return m.line >= 0 ? " (line " + std::to_string(m.line + 1) + ")" : "";
}

std::string lineNumber(const YAML::Node& n) { return n.Mark().line >= 0 ? std::to_string(n.Mark().line + 1) : "?"; }

// Every mapping in the document, at any depth (inside lists too): each key a plain value,
// given once. Bounded by MapReader::kMaxDepth and kMaxNodes whatever the input (an alias
// can make a document refer to itself).
void checkKeys(const YAML::Node& node, const std::string& path, const std::string& source, int depth, int& nodes) {
  if (++nodes > MapReader::kMaxNodes)
    throw ConfigError(source + ": more than " + std::to_string(MapReader::kMaxNodes) + " YAML nodes: not a configuration file");
  if (depth > MapReader::kMaxDepth)
    throw ConfigError(source + ": key '" + path + "' nests deeper than " + std::to_string(MapReader::kMaxDepth) + " levels" + lineOf(node));
  if (node.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : node) {
      if (!kv.first.IsScalar())
        throw ConfigError(source + ": a key under '" + (path.empty() ? std::string("the top level") : path) +
                          "' is not a plain name (a list, a mapping or empty)" + lineOf(kv.first));
      const std::string k = kv.first.Scalar();
      const std::string p = path.empty() ? k : path + "." + k;
      if (!seen.insert(k).second) {
        std::string first_line = "?";
        for (const auto& other : node) {
          if (other.first.Scalar() == k) {
            first_line = lineNumber(other.first);
            break;
          }
        }
        throw ConfigError(source + ": key '" + p + "' appears twice (lines " + first_line + " and " + lineNumber(kv.first) +
                          "); give it once");
      }
      checkKeys(kv.second, p, source, depth + 1, nodes);
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) checkKeys(node[i], path + "[" + std::to_string(i) + "]", source, depth + 1, nodes);
  }
}
}  // namespace

MapReader::MapReader(YAML::Node node, std::string path, std::shared_ptr<const std::string> source,
                     std::shared_ptr<std::set<std::string>> consumed)
    : node_(std::move(node)), path_(std::move(path)), source_(std::move(source)), consumed_(std::move(consumed)) {}

MapReader MapReader::fromString(const std::string& text, const std::string& source) {
  // Every document is parsed: a second one ("---") would otherwise be dropped unread.
  std::vector<YAML::Node> docs;
  try {
    docs = YAML::LoadAll(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source + ": malformed YAML at line " + std::to_string(e.mark.line + 1) + ", column " +
                      std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  if (docs.size() > 1) {
    const YAML::Node& second = docs[1];
    std::string first_key;
    if (second.IsMap() && second.begin() != second.end() && second.begin()->first.IsScalar())
      first_key = ", first key '" + second.begin()->first.Scalar() + "'";
    throw ConfigError(source + ": a second YAML document (after '---')" + first_key + lineOf(second) +
                      ": a configuration file holds one document; merge it into the first or remove it");
  }
  const YAML::Node root = docs.empty() ? YAML::Node() : docs.front();
  if (!root.IsMap()) throw ConfigError(source + ": the top level must be a mapping of keys to values");
  int nodes = 0;
  checkKeys(root, "", source, 0, nodes);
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
  if (n.IsNull()) fail(key, "has no value");
  if (!n.IsScalar()) fail(key, "must be a single value, not a list or mapping");
  return n;
}

namespace {
// A number or flag must be a plain scalar (yaml-cpp's tag "?") or carry one of the YAML core
// tags of its type: a quoted "0.5" (tag "!") or `!!str 0.5` is a string, whatever it spells.
bool plainOr(const YAML::Node& n, std::initializer_list<const char*> tags) {
  const std::string& t = n.Tag();
  if (t == "?") return true;
  for (const char* ok : tags) {
    if (t == ok) return true;
  }
  return false;
}
constexpr const char* kFloatTag = "tag:yaml.org,2002:float";
constexpr const char* kIntTag = "tag:yaml.org,2002:int";
constexpr const char* kBoolTag = "tag:yaml.org,2002:bool";
}  // namespace

void MapReader::read(const std::string& key, double& out) const {
  if (!has(key)) return;
  const YAML::Node n = scalar(key);
  if (!plainOr(n, {kFloatTag, kIntTag})) fail(key, "expects a number, got the string '" + n.Scalar() + "' (write it unquoted)");
  double v = 0.0;
  if (!YAML::convert<double>::decode(n, v)) fail(key, "= '" + n.Scalar() + "': expected a number");
  if (!std::isfinite(v)) fail(key, "= '" + n.Scalar() + "': must be a finite number");
  out = v;
}

void MapReader::read(const std::string& key, double& out, const Range& range) const {
  if (!has(key)) return;
  double v = out;
  read(key, v);
  if (!range.contains(v)) fail(key, "must be in " + range.str() + ", got " + formatNumber(v));
  out = v;
}

void MapReader::read(const std::string& key, int& out) const {
  if (!has(key)) return;
  const YAML::Node n = scalar(key);
  if (!plainOr(n, {kIntTag})) fail(key, "expects an integer, got the string '" + n.Scalar() + "' (write it unquoted)");
  int v = 0;
  if (!YAML::convert<int>::decode(n, v)) fail(key, "= '" + n.Scalar() + "': expected an integer");
  out = v;
}

void MapReader::read(const std::string& key, bool& out) const {
  if (!has(key)) return;
  const YAML::Node n = scalar(key);
  if (!plainOr(n, {kBoolTag})) fail(key, "expects true or false, got the string '" + n.Scalar() + "' (write it unquoted)");
  bool v = false;
  if (!YAML::convert<bool>::decode(n, v)) fail(key, "= '" + n.Scalar() + "': expected true or false");
  out = v;
}

void MapReader::read(const std::string& key, std::vector<int>& out) const {
  if (!has(key)) return;
  const YAML::Node n = node_[key];
  consumed_->insert(keyPath(key));
  if (!n.IsSequence()) fail(key, "must be a list of integers, e.g. [3] or [3, 5]");
  std::vector<int> v;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const YAML::Node e = n[i];
    const std::string p = keyPath(key) + "[" + std::to_string(i) + "]";
    int x = 0;
    if (!e.IsScalar() || !plainOr(e, {kIntTag}) || !YAML::convert<int>::decode(e, x))
      throw ConfigError(*source_ + ": key '" + p + "' must be an integer" + lineOf(e));
    v.push_back(x);
  }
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

std::string MapReader::lineOfPath(const std::string& key_path) const {
  // Walk "a.b[2].c" from this mapping; the path is the full one, so strip our own prefix.
  std::string rest = key_path;
  if (!path_.empty()) {
    if (rest.compare(0, path_.size() + 1, path_ + ".") != 0) return "";
    rest = rest.substr(path_.size() + 1);
  }
  YAML::Node n = node_;
  YAML::Node key_node;
  std::size_t pos = 0;
  while (pos <= rest.size()) {
    const std::size_t dot = rest.find('.', pos);
    std::string part = rest.substr(pos, dot == std::string::npos ? std::string::npos : dot - pos);
    std::size_t index = std::string::npos;
    if (const std::size_t br = part.find('['); br != std::string::npos) {
      index = static_cast<std::size_t>(std::strtoul(part.c_str() + br + 1, nullptr, 10));
      part = part.substr(0, br);
    }
    if (!n.IsMap() || !n[part]) return "";
    for (const auto& kv : n) {
      if (kv.first.IsScalar() && kv.first.Scalar() == part) {
        key_node.reset(kv.first);
        break;
      }
    }
    // reset(), not operator=: assigning one YAML::Node to another that refers to a node
    // rebinds the referred node itself (the document is changed; a later walk breaks).
    n.reset(n[part]);
    if (index != std::string::npos) {
      if (!n.IsSequence() || index >= n.size()) return "";
      n.reset(n[index]);
      key_node.reset(n);
    }
    if (dot == std::string::npos) break;
    pos = dot + 1;
  }
  return key_node ? lineOf(key_node) : "";
}

void MapReader::finish() const {
  std::string first;
  collectUnread(node_, path_, first);
  if (!first.empty()) throw ConfigError(*source_ + ": unknown key '" + first + " (misspelt, or not used by this version)");
}

}  // namespace mobidock::config
