#include "stdout_capture.h"

#include <unistd.h>

#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace riderless::gains::internal {

StdoutCapture::StdoutCapture(bool echo_to_stderr) : echo_(echo_to_stderr) {
  std::fflush(stdout);
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("StdoutCapture: pipe() failed");
  saved_stdout_ = dup(STDOUT_FILENO);
  if (saved_stdout_ < 0 || dup2(fds[1], STDOUT_FILENO) < 0) {
    close(fds[0]);
    close(fds[1]);
    throw std::runtime_error("StdoutCapture: cannot redirect stdout");
  }
  close(fds[1]);  // fd 1 is now the only write end, so restoring it ends the reader
  read_end_ = fds[0];
  reader_ = std::thread([this] {
    char buffer[4096];
    for (;;) {
      const ssize_t n = read(read_end_, buffer, sizeof buffer);
      if (n <= 0) break;
      text_.append(buffer, static_cast<size_t>(n));
      if (echo_) {
        ssize_t off = 0;
        while (off < n) {
          const ssize_t w = write(STDERR_FILENO, buffer + off, static_cast<size_t>(n - off));
          if (w <= 0) break;
          off += w;
        }
      }
    }
  });
}

StdoutCapture::~StdoutCapture() { Finish(); }

const std::string& StdoutCapture::Finish() {
  if (!finished_) {
    finished_ = true;
    std::fflush(stdout);
    dup2(saved_stdout_, STDOUT_FILENO);
    close(saved_stdout_);
    reader_.join();
    close(read_end_);
  }
  return text_;
}

int CountLinesStartingWith(const std::string& log, const std::string& prefix) {
  std::istringstream is(log);
  std::string line;
  int count = 0;
  while (std::getline(is, line)) {
    const auto first = line.find_first_not_of(" \t");
    if (first != std::string::npos && line.compare(first, prefix.size(), prefix) == 0) ++count;
  }
  return count;
}

}  // namespace riderless::gains::internal
