#pragma once

/// @file
/// A child process started by a riderless tool (the `riderless run` umbrella, the bench, the
/// integration tests): its stdout is captured to a file to be read back (summaries are JSON
/// on stdout), its stderr either captured too or passed through to ours.

#include <sys/types.h>

#include <chrono>
#include <map>
#include <string>
#include <vector>

namespace riderless::process {

/// The folder holding this executable (from /proc/self/exe): where its sibling tools are.
std::string ExecutableDir();

class ChildProcess {
 public:
  enum class Stderr { kCapture, kInherit };

  /// Starts `argv[0]` (a path) with the rest as arguments and `env` added to this process's
  /// environment; with `cpus`, the child and every thread it makes may run on those CPUs only
  /// (empty: where the calling thread may). Throws std::runtime_error if it cannot be started.
  ChildProcess(std::vector<std::string> argv, std::map<std::string, std::string> env = {},
               Stderr err = Stderr::kCapture, std::vector<int> cpus = {});
  ~ChildProcess();  // kills the process if it is still running, removes the capture files
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  /// Waits for exit; returns the exit code, 128+signal if killed by one, or -1 on timeout
  /// (the process is then left running).
  int Wait(std::chrono::milliseconds timeout);
  /// Sends `sig` and waits up to `grace`; SIGKILL after that.
  int Stop(int sig, std::chrono::milliseconds grace);
  void Kill();
  bool Running();
  pid_t pid() const { return pid_; }
  const std::vector<std::string>& argv() const { return argv_; }

  std::string Stdout() const;
  std::string Stderr() const;  ///< "" when passed through
  std::vector<std::string> StdoutLines() const;  ///< non-empty lines
  /// The command line and both outputs, for error messages.
  std::string Describe() const;

 private:
  std::vector<std::string> argv_;
  std::string out_path_, err_path_;
  pid_t pid_ = -1;
  int status_ = -1;
  bool exited_ = false;
};

}  // namespace riderless::process
