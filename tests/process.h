#pragma once

// Real processes for the integration tests (riderless::process::ChildProcess) and where the
// executables under test are.

#include <string>

#include "riderless/process/child_process.h"

namespace riderless::testing {

using Process = process::ChildProcess;

/// <build>/bin: the riderless executables.
inline std::string BinDir() { return RIDERLESS_BIN_DIR; }
/// <build>/tests: test helpers such as bus_probe.
inline std::string TestBinDir() { return RIDERLESS_TEST_BIN_DIR; }
/// The source tree (for shipped files such as gains/schedules/).
inline std::string SourceDir() { return RIDERLESS_SOURCE_DIR; }

}  // namespace riderless::testing
