#pragma once

// Private to gains/src. CSDP and DSDP print their iteration logs with printf on stdout,
// which belongs to the tools' own output. While one of them runs, StdoutCapture points
// file descriptor 1 at a pipe; a reader thread copies what arrives to stderr (when echoing)
// and keeps it, so the backend can count iterations from the log afterwards.

#include <string>
#include <thread>

namespace riderless::gains::internal {

class StdoutCapture {
 public:
  explicit StdoutCapture(bool echo_to_stderr);
  ~StdoutCapture();
  StdoutCapture(const StdoutCapture&) = delete;
  StdoutCapture& operator=(const StdoutCapture&) = delete;

  /// Restores stdout and returns everything that was printed. Idempotent.
  const std::string& Finish();

 private:
  bool echo_;
  int saved_stdout_ = -1;
  int read_end_ = -1;
  bool finished_ = false;
  std::string text_;
  std::thread reader_;
};

/// Number of lines of `log` that start with `prefix`.
int CountLinesStartingWith(const std::string& log, const std::string& prefix);

}  // namespace riderless::gains::internal
