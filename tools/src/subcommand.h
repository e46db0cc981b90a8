#pragma once

/// @file
/// The `riderless` umbrella's subcommands. Each lives in its own `<name>_command.cc`, which
/// defines `Subcommand Add<Name>(CLI::App& riderless)`: it adds its CLI11 subcommand with
/// its options and returns what runs once they are parsed. `subcommands.cc` lists them, one
/// line each; `riderless_main.cc` only dispatches.

#include <functional>
#include <vector>

namespace CLI {
class App;
}

namespace riderless::tools {

struct Subcommand {
  CLI::App* app = nullptr;    ///< the CLI11 subcommand (owned by the parent App)
  std::function<int()> run;   ///< called after a successful parse; returns the exit code
};

using AddSubcommand = Subcommand (*)(CLI::App& riderless);

/// The dispatch table, in the order `riderless --help` lists the subcommands.
const std::vector<AddSubcommand>& Subcommands();

}  // namespace riderless::tools
