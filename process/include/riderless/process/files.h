#pragma once

/// @file
/// Reading a whole file and finding a program on $PATH: what several tools and the plant's
/// plots need. In a library of its own (riderless_files), so that the plant's simulation can
/// use it without the rest of the process helpers.

#include <optional>
#include <string>

namespace riderless::process {

/// The whole file, or nullopt when it cannot be read.
std::optional<std::string> ReadFile(const std::string& path);
/// The whole file; throws std::runtime_error "<path>: cannot be read" when it cannot.
std::string ReadFileOrThrow(const std::string& path);
/// The first executable `program` in $PATH (an empty entry is the current directory), or ""
/// when there is none.
std::string FindOnPath(const std::string& program);

}  // namespace riderless::process
