#pragma once
// The device transports behind io/stream_transport's interface: serial ports (libserialport, a
// pseudo-terminal as a virtual port) and OSC (liblo). Only stream_transport.cpp includes this.
#include <memory>

#include "io/stream_transport.hpp"

namespace ta::io {

std::unique_ptr<FrameReceiver> openSerialReceiver(const StreamAddress& address);
// serial://DEVICE writes to the device; pty://LINK creates a pseudo-terminal, links LINK to its
// device and writes to its master side (a virtual serial port for tests and demos).
std::unique_ptr<FrameSender> openSerialSender(const StreamAddress& address);
std::unique_ptr<FrameReceiver> openOscReceiver(const StreamAddress& address);
std::unique_ptr<FrameSender> openOscSender(const StreamAddress& address);

}  // namespace ta::io
