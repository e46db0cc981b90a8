# riderless_board: the board link (board/PROTOCOL.md): the frame codec, what the raw readings
# mean, and the serial port. No DDS and no bicycle model: the gateway (plant/) and the board
# emulator (plant/) stand on it, and so could a board's firmware tests.

riderless_library(riderless_board
  SOURCES src/protocol.cc src/serial_port.cc)

riderless_test(riderless_board_test
  SOURCES src/protocol_test.cc src/serial_port_test.cc
  DEPS riderless_board
  LABELS board)
