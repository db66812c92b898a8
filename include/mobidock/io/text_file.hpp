// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <optional>
#include <string>

namespace mobidock::io {

/// The whole content of a text file, or nullopt if it cannot be opened or read. Set-up only.
std::optional<std::string> readTextFile(const std::string& path);

}  // namespace mobidock::io
