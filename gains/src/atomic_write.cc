// WriteFileAtomically (declared in gain_schedule.h): the schedule's file is replaced whole or
// not at all, because a controller watching it may load it the moment it changes.

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

#include "riderless/gains/gain_schedule.h"

namespace riderless::gains {

void WriteFileAtomically(const std::string& path, std::string_view contents) {
  const std::filesystem::path target(path);
  const std::filesystem::path dir =
      target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
  std::string tmpl = (dir / ("." + target.filename().string() + ".tmp.XXXXXX")).string();
  const int fd = mkstemp(tmpl.data());
  if (fd < 0) {
    throw std::runtime_error(path + ": cannot create a temporary file in " + dir.string() +
                             " (" + std::strerror(errno) + "); the file was not changed");
  }
  auto fail = [&](const char* step) {
    const int err = errno;
    close(fd);
    unlink(tmpl.c_str());
    throw std::runtime_error(path + ": " + step + " failed (" + std::strerror(err) +
                             "); the file was not changed");
  };
  std::size_t off = 0;
  while (off < contents.size()) {
    const ssize_t w = write(fd, contents.data() + off, contents.size() - off);
    if (w < 0) {
      if (errno == EINTR) continue;
      fail("writing the temporary file");
    }
    off += static_cast<std::size_t>(w);
  }
  if (fchmod(fd, 0644) != 0) fail("fchmod");
  if (fsync(fd) != 0) fail("fsync");
  if (close(fd) != 0) {
    const int err = errno;
    unlink(tmpl.c_str());
    throw std::runtime_error(path + ": close failed (" + std::strerror(err) +
                             "); the file was not changed");
  }
  if (std::rename(tmpl.c_str(), path.c_str()) != 0) {
    const int err = errno;
    unlink(tmpl.c_str());
    throw std::runtime_error(path + ": rename failed (" + std::strerror(err) +
                             "); the file was not changed");
  }
  // Make the rename itself durable.
  const int dfd = open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (dfd >= 0) {
    fsync(dfd);
    close(dfd);
  }
}

}  // namespace riderless::gains
