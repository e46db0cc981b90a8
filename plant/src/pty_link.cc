#include "pty_link.h"

#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "riderless/board/serial_port.h"

namespace riderless::plant {

PtyLink::PtyLink(std::string link, int baud)
    : link_(std::move(link)), baud_(baud), speed_(board::BaudConstant(baud)) {}

PtyLink::~PtyLink() { Unplug(); }

void PtyLink::Plug() {
  Unplug();
  std::array<char, 256> name{};
  termios t{};
  ::cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD | CS8;
  ::cfsetispeed(&t, speed_);
  ::cfsetospeed(&t, speed_);
  if (::openpty(&master_, &slave_, name.data(), &t, nullptr) != 0) {
    throw std::runtime_error(std::string("openpty: ") + std::strerror(errno));
  }
  // The emulator keeps the slave open itself, so that the master never reads EIO while no
  // host is attached (a board streams whether anyone listens or not).
  ::fcntl(master_, F_SETFL, ::fcntl(master_, F_GETFL) | O_NONBLOCK);
  ::fcntl(master_, F_SETFD, FD_CLOEXEC);
  ::fcntl(slave_, F_SETFD, FD_CLOEXEC);
  device_ = name.data();
  // Atomically: a host retrying the link never sees it missing or half-made.
  const std::string tmp = link_ + ".tmp" + std::to_string(::getpid());
  ::unlink(tmp.c_str());
  if (::symlink(device_.c_str(), tmp.c_str()) != 0 || ::rename(tmp.c_str(), link_.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    Unplug();
    throw std::runtime_error("cannot make the link " + link_ + " → pty: " + why);
  }
}

void PtyLink::Unplug() {
  if (master_ < 0) return;
  ::unlink(link_.c_str());
  ::close(master_);
  ::close(slave_);
  master_ = slave_ = -1;
  device_.clear();
}

bool PtyLink::BaudMatches() const {
  termios t{};
  if (slave_ < 0 || ::tcgetattr(slave_, &t) != 0) return true;
  return ::cfgetospeed(&t) == speed_;
}

bool PtyLink::Write(std::span<const std::uint8_t> bytes) {
  if (master_ < 0) return false;
  const ssize_t n = ::write(master_, bytes.data(), bytes.size());
  return n == static_cast<ssize_t>(bytes.size());
}

std::size_t PtyLink::Read(std::span<std::uint8_t> out) {
  if (master_ < 0) return 0;
  const ssize_t n = ::read(master_, out.data(), out.size());
  return n > 0 ? static_cast<std::size_t>(n) : 0;
}

}  // namespace riderless::plant
