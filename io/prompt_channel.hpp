#pragma once
// The prompt channel (docs/recording.md#prompts): UDP datagrams of one JSON line each between the
// recorder, which announces each prompt to udp://HOST:PORT, and whoever plays or watches the
// participant (the virtual robot, a real robot's controller, another program), which listens on
// that port and may answer (a survey) to the datagram's sender.
#include <cstdint>
#include <memory>
#include <string>

#include "io/stream_transport.hpp"

namespace ta::io {

class PromptChannel {
 public:
  // The announcing side: sends to `address` (udp://HOST:PORT) from a port of its own.
  static std::unique_ptr<PromptChannel> announceTo(const StreamAddress& address);
  // The listening side: binds `address`; replies go to the last sender.
  static std::unique_ptr<PromptChannel> listenOn(const StreamAddress& address);
  ~PromptChannel();
  PromptChannel(const PromptChannel&) = delete;
  PromptChannel& operator=(const PromptChannel&) = delete;

  // One line (a '\n' is appended); a datagram nobody receives is dropped silently.
  void send(const std::string& line);
  // Waits up to timeoutMs for a datagram; false when none came. Trailing newlines are removed.
  bool receive(std::string& line, int timeoutMs);
  uint16_t port() const { return port_; }

 private:
  PromptChannel() = default;
  int fd_ = -1;
  uint16_t port_ = 0;
  bool havePeer_ = false;
  bool listening_ = false;
  uint8_t peer_[16] = {};  // sockaddr_in of the target or the last sender
};

}  // namespace ta::io
