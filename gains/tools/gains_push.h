#pragma once

// `riderless-gains push FILE`: send a gain schedule to the controllers of one bicycle over
// riderless/gains and wait for their acknowledgement on riderless/gains_ack.

#include <functional>

namespace CLI {
class App;
}

namespace riderless::gains_tool {

using Action = std::function<int()>;

/// Adds the `push` subcommand; its action is stored in *action when it is chosen.
/// Exit codes of the action: 0 accepted, 1 rejected by the controller, 2 bad input (the file
/// fails the local parse; --force sends it anyway), 3 no acknowledgement in time.
void AddPushCommand(CLI::App& app, Action* action);

}  // namespace riderless::gains_tool
