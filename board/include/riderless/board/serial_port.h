#pragma once

/// @file
/// A serial device opened raw (termios: 8 data bits, no parity, one stop bit, no flow
/// control, no line discipline), non-blocking, for the board link. Works the same on a USB
/// serial adapter, a UART and a pseudo-terminal (where the baud rate is only a setting).

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace riderless::board {

/// The termios speeds Linux offers for `baud`, or throws std::invalid_argument listing them.
unsigned BaudConstant(int baud);

class SerialPort {
 public:
  SerialPort() = default;
  ~SerialPort() { Close(); }
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  /// Opens `device` raw at `baud`. Returns false (and says why in error()) if the device is
  /// not there or refuses; throws std::invalid_argument for a baud rate Linux does not have.
  bool Open(const std::string& device, int baud);
  void Close();
  bool is_open() const { return fd_ >= 0; }
  int fd() const { return fd_; }
  const std::string& error() const { return error_; }

  /// Waits up to `timeout_ns` for bytes (poll). Returns false on timeout; sets hung_up()
  /// when the device went away (the other end closed, the adapter was unplugged).
  bool WaitReadable(std::int64_t timeout_ns);
  /// Reads what is there (non-blocking); returns the count, 0 if none. A read error or a
  /// hang-up sets hung_up().
  std::size_t Read(std::span<std::uint8_t> out);
  /// Writes the whole frame or nothing new (a full output buffer drops the frame: a stale
  /// command is worse than none). Returns false if it could not.
  bool Write(std::span<const std::uint8_t> bytes);
  bool hung_up() const { return hung_up_; }

 private:
  int fd_ = -1;
  bool hung_up_ = false;
  std::string error_;
};

}  // namespace riderless::board
