// riderless: the umbrella command. Each subcommand is its own file (subcommand.h); this
// only builds the command line from the dispatch table and runs the one that was asked for.

#include <vector>

#include <CLI/CLI.hpp>

#include "riderless/process/cli.h"
#include "subcommand.h"

int main(int argc, char** argv) {
  return riderless::process::RunMain("riderless", [&] {
    CLI::App app{"riderless: a DDS-based control system that keeps a riderless bicycle upright",
                 "riderless"};
    app.require_subcommand(1);
    app.footer("Exit status: each subcommand's --help says (run: 0 as the scenario expects, 1 a "
               "controlled bicycle fell or the monitor ended at ERROR/STALE; 2 usage everywhere).");
    std::vector<riderless::tools::Subcommand> subcommands;
    for (const auto add : riderless::tools::Subcommands()) subcommands.push_back(add(app));
    riderless::process::ParseOrExit(app, argc, argv);
    for (const auto& s : subcommands) {
      if (s.app->parsed()) return s.run();
    }
    return riderless::process::kExitUsage;  // unreachable: require_subcommand(1)
  });
}
