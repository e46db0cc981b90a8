#include "riderless/board/serial_port.h"

#include "riderless/board/clock.h"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace riderless::board {

unsigned BaudConstant(int baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 921600: return B921600;
    case 1000000: return B1000000;
    case 1500000: return B1500000;
    case 2000000: return B2000000;
    case 3000000: return B3000000;
    default:
      throw std::invalid_argument("baud rate " + std::to_string(baud) +
                                  " is not a termios speed; expected one of 9600, 19200, 38400, "
                                  "57600, 115200, 230400, 460800, 500000, 921600, 1000000, "
                                  "1500000, 2000000, 3000000");
  }
}

bool SerialPort::Open(const std::string& device, int baud) {
  Close();
  const unsigned speed = BaudConstant(baud);
  hung_up_ = false;
  fd_ = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    error_ = device + ": " + std::strerror(errno);
    return false;
  }
  termios t{};
  if (::tcgetattr(fd_, &t) != 0) {
    error_ = device + ": not a serial device (" + std::strerror(errno) + ")";
    Close();
    return false;
  }
  ::cfmakeraw(&t);  // 8N1-capable raw mode: no echo, no line editing, no CR/LF mapping
  t.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS);
  t.c_cflag |= CLOCAL | CREAD | CS8;
  t.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  // VMIN 1: a read with nothing there is EAGAIN (non-blocking), so that a 0 means the end
  // (with VMIN 0 Linux returns 0 for "no data" too, which would look like a hang-up).
  t.c_cc[VMIN] = 1;
  t.c_cc[VTIME] = 0;
  ::cfsetispeed(&t, speed);
  ::cfsetospeed(&t, speed);
  if (::tcsetattr(fd_, TCSANOW, &t) != 0) {
    error_ = device + ": cannot set " + std::to_string(baud) + " baud raw (" +
             std::strerror(errno) + ")";
    Close();
    return false;
  }
  ::tcflush(fd_, TCIOFLUSH);  // what an earlier session left in the buffers is not ours
  error_.clear();
  return true;
}

void SerialPort::Close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool SerialPort::WaitReadable(std::int64_t timeout_ns) {
  if (fd_ < 0) return false;
  pollfd p{fd_, POLLIN, 0};
  const timespec ts = ToTimespec(timeout_ns);
  const int r = ::ppoll(&p, 1, &ts, nullptr);
  if (r <= 0) return false;
  if ((p.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0 && (p.revents & POLLIN) == 0) {
    hung_up_ = true;
    return false;
  }
  return true;
}

std::size_t SerialPort::Read(std::span<std::uint8_t> out) {
  if (fd_ < 0) return 0;
  const ssize_t n = ::read(fd_, out.data(), out.size());
  if (n > 0) return static_cast<std::size_t>(n);
  // A pty whose other end closed reads EIO; a vanished USB adapter reads 0 or ENODEV/EIO.
  if (n == 0 || (errno != EAGAIN && errno != EINTR)) hung_up_ = true;
  return 0;
}

bool SerialPort::Write(std::span<const std::uint8_t> bytes) {
  if (fd_ < 0) return false;
  std::size_t done = 0;
  for (int tries = 0; done < bytes.size() && tries < 3; ++tries) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EINTR) {
      hung_up_ = true;
      return false;
    }
    if (done == 0) return false;  // nothing written: drop the frame whole
    // Part of the frame is out: finish it within a millisecond or leave a torn frame,
    // which the board's CRC refuses.
    pollfd p{fd_, POLLOUT, 0};
    ::poll(&p, 1, 1);
  }
  return done == bytes.size();
}

}  // namespace riderless::board
