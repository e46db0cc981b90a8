#pragma once

// Real processes for the integration tests: start an executable from <build>/bin (or
// <build>/tests), capture its output, wait with a timeout, signal it.

#include <sys/types.h>

#include <chrono>
#include <map>
#include <string>
#include <vector>

namespace riderless::testing {

/// Directory of the built executables, from the RIDERLESS_BIN_DIR compile definition.
std::string BinDir();
std::string TestBinDir();

class Process {
 public:
  /// Starts `argv[0]` (a path) with the rest as arguments and `env` added to this
  /// process's environment. stdout and stderr go to files read by Stdout()/Stderr().
  Process(std::vector<std::string> argv, std::map<std::string, std::string> env = {});
  ~Process();  // kills the process if it is still running
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  /// Waits for exit; returns the exit code, 128+signal if killed by one, or -1 on timeout
  /// (the process is then left running).
  int Wait(std::chrono::milliseconds timeout);
  /// Sends `sig` (SIGINT by default) and waits; SIGKILL if it does not end in `grace`.
  int Stop(int sig, std::chrono::milliseconds grace);
  void Kill();
  bool Running();
  pid_t pid() const { return pid_; }

  std::string Stdout() const;
  std::string Stderr() const;
  /// Lines of stdout so far.
  std::vector<std::string> StdoutLines() const;
  /// For failure messages: the command line and both outputs.
  std::string Describe() const;

 private:
  std::vector<std::string> argv_;
  std::string out_path_, err_path_;
  pid_t pid_ = -1;
  int status_ = -1;
  bool exited_ = false;
};

}  // namespace riderless::testing
