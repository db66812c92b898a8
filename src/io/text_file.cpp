// SPDX-License-Identifier: Apache-2.0
#include "mobidock/io/text_file.hpp"

#include <fstream>
#include <sstream>

namespace mobidock::io {

std::optional<std::string> readTextFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return std::nullopt;
  return ss.str();
}

}  // namespace mobidock::io
