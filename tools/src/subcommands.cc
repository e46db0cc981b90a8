#include "subcommand.h"

namespace riderless::tools {

// The dispatch table: adding a subcommand is its file (<name>_command.cc, defining
// `Subcommand Add<Name>(CLI::App&)`) and one line here.
#define RIDERLESS_SUBCOMMANDS(X) \
  X(Run)                         \
  X(Security)                    \
  X(Plot)                        \
  X(Report)                      \
  X(Echo)                        \
  X(Topics)                      \
  X(Soak)                        \
  /* end of the table */

#define RIDERLESS_DECLARE(Name) Subcommand Add##Name(CLI::App& riderless);
RIDERLESS_SUBCOMMANDS(RIDERLESS_DECLARE)
#undef RIDERLESS_DECLARE

const std::vector<AddSubcommand>& Subcommands() {
#define RIDERLESS_ENTRY(Name) &Add##Name,
  static const std::vector<AddSubcommand> table = {RIDERLESS_SUBCOMMANDS(RIDERLESS_ENTRY)};
#undef RIDERLESS_ENTRY
  return table;
}

}  // namespace riderless::tools
