#include "riderless/board/serial_port.h"

#include <pty.h>
#include <unistd.h>

#include <array>
#include <string>

#include <gtest/gtest.h>

namespace riderless::board {
namespace {

struct Pty {
  int master = -1, slave = -1;
  std::string path;
  Pty() {
    std::array<char, 128> name{};
    if (::openpty(&master, &slave, name.data(), nullptr, nullptr) != 0) throw std::runtime_error("openpty");
    path = name.data();
  }
  ~Pty() {
    if (master >= 0) ::close(master);
    if (slave >= 0) ::close(slave);
  }
};

TEST(SerialPortTest, RawBytesBothWaysOnAPty) {
  Pty pty;
  SerialPort port;
  ASSERT_TRUE(port.Open(pty.path, 460800)) << port.error();
  // Raw: a 0x0A stays a 0x0A, a 0x03 is no signal, nothing echoes back.
  const std::array<std::uint8_t, 5> out{0x00, 0x0A, 0x03, 0x0D, 0xFF};
  ASSERT_TRUE(port.Write(out));
  std::array<std::uint8_t, 16> got{};
  ASSERT_EQ(::read(pty.master, got.data(), got.size()), 5);
  EXPECT_EQ(std::vector<std::uint8_t>(got.begin(), got.begin() + 5),
            std::vector<std::uint8_t>(out.begin(), out.end()));
  ASSERT_EQ(::write(pty.master, out.data(), out.size()), 5);
  ASSERT_TRUE(port.WaitReadable(1'000'000'000));
  EXPECT_EQ(port.Read(got), 5u);
  EXPECT_FALSE(port.WaitReadable(10'000'000));  // no echo of what we wrote
  EXPECT_EQ(port.Read(got), 0u);                 // nothing there is not the end
  EXPECT_FALSE(port.hung_up());
}

TEST(SerialPortTest, TheOtherEndClosingIsAHangUp) {
  Pty pty;
  SerialPort port;
  ASSERT_TRUE(port.Open(pty.path, 115200)) << port.error();
  ::close(pty.slave);
  pty.slave = -1;
  ::close(pty.master);
  pty.master = -1;
  std::array<std::uint8_t, 16> got{};
  port.WaitReadable(100'000'000);
  port.Read(got);
  EXPECT_TRUE(port.hung_up());
}

TEST(SerialPortTest, MissingDeviceAndBadBaudAreClearErrors) {
  SerialPort port;
  EXPECT_FALSE(port.Open("/dev/riderless-no-such-board", 460800));
  EXPECT_NE(port.error().find("No such file"), std::string::npos) << port.error();
  EXPECT_FALSE(port.Open("/dev/null", 460800));
  EXPECT_NE(port.error().find("not a serial device"), std::string::npos) << port.error();
  EXPECT_THROW(port.Open("/dev/null", 12345), std::invalid_argument);
}

}  // namespace
}  // namespace riderless::board
