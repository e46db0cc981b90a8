#pragma once

// The emulated board's end of the serial link: a pseudo-terminal whose slave a symlink at
// LINK names (as udev names a USB serial adapter), which can be "unplugged" (closed, link
// removed) and "replugged" (a new pty, the link moved to it). Private to plant/.

#include <cstdint>
#include <span>
#include <string>

namespace riderless::plant {

class PtyLink {
 public:
  /// `baud` is what the board's UART runs at; the emulator compares the host's setting.
  PtyLink(std::string link, int baud);
  ~PtyLink();
  PtyLink(const PtyLink&) = delete;
  PtyLink& operator=(const PtyLink&) = delete;

  /// Creates the pty and points the link at it (replacing what was there). Throws
  /// std::runtime_error with the reason if it cannot.
  void Plug();
  /// Closes the pty and removes the link: the host's reads end in a hang-up.
  void Unplug();
  bool plugged() const { return master_ >= 0; }
  int fd() const { return master_; }
  const std::string& device() const { return device_; }
  const std::string& link() const { return link_; }

  /// True if the host set the slave to the board's baud rate (or has not opened it yet and
  /// left the emulator's own setting).
  bool BaudMatches() const;

  /// Non-blocking. Write returns false if the pty's buffer is full (nobody reading).
  bool Write(std::span<const std::uint8_t> bytes);
  std::size_t Read(std::span<std::uint8_t> out);

 private:
  std::string link_;
  int baud_;
  unsigned speed_;
  int master_ = -1, slave_ = -1;
  std::string device_;
};

}  // namespace riderless::plant
