#pragma once

/// @file
/// What every riderless executable does with its command line: CLI11 parsing, `--help`,
/// and bad input answered with one line on stderr and exit code 2.

#include <functional>
#include <string_view>

namespace CLI {
class App;
}

namespace riderless::process {

inline constexpr int kExitUsage = 2;

/// Parses argv into `app`. On --help prints usage and exits 0; on a bad or missing option
/// prints "<program>: <what was wrong>" (CLI11 names the option and what it accepts) and
/// exits 2.
void ParseOrExit(CLI::App& app, int argc, char** argv);

/// Runs `body`, turning an escaped std::exception into "<program>: error: <what>" on stderr
/// and exit code 1 (std::invalid_argument: exit code 2, it is the user's input).
int RunMain(std::string_view program, const std::function<int()>& body);

}  // namespace riderless::process
