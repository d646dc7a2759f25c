#include "io/prompt_channel.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "core/error.hpp"

namespace ta::io {
namespace {

sockaddr_in socketAddress(const StreamAddress& a) {
  if (a.kind != StreamAddress::Kind::Udp)
    throw InputError(a.toString(), "a prompt channel address udp://HOST:PORT");
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(a.port);
  const std::string host = a.host == "localhost" ? "127.0.0.1" : a.host;
  if (inet_pton(AF_INET, host.c_str(), &sa.sin_addr) != 1)
    throw InputError(a.toString(), "an IPv4 address such as 127.0.0.1");
  return sa;
}

int udpSocket() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
  return fd;
}

}  // namespace

std::unique_ptr<PromptChannel> PromptChannel::announceTo(const StreamAddress& address) {
  const sockaddr_in target = socketAddress(address);
  std::unique_ptr<PromptChannel> c(new PromptChannel);
  c->fd_ = udpSocket();
  sockaddr_in any{};
  any.sin_family = AF_INET;
  any.sin_addr.s_addr = target.sin_addr.s_addr;
  if (::bind(c->fd_, reinterpret_cast<const sockaddr*>(&any), sizeof any) != 0)
    throw std::runtime_error("cannot open a prompt channel to " + address.toString() + ": " +
                             std::strerror(errno));
  c->port_ = boundPort(c->fd_);
  std::memcpy(c->peer_, &target, sizeof target);
  c->havePeer_ = true;
  return c;
}

std::unique_ptr<PromptChannel> PromptChannel::listenOn(const StreamAddress& address) {
  const sockaddr_in at = socketAddress(address);
  std::unique_ptr<PromptChannel> c(new PromptChannel);
  c->fd_ = udpSocket();
  if (::bind(c->fd_, reinterpret_cast<const sockaddr*>(&at), sizeof at) != 0)
    throw std::runtime_error("cannot listen for prompts on " + address.toString() + ": " +
                             std::strerror(errno));
  c->port_ = boundPort(c->fd_);
  c->listening_ = true;
  return c;
}

PromptChannel::~PromptChannel() {
  if (fd_ >= 0) ::close(fd_);
}

void PromptChannel::send(const std::string& line) {
  if (!havePeer_) return;
  const std::string datagram = line + "\n";
  // Dropped when nobody listens (ECONNREFUSED) or the buffer is full: prompts are repeated.
  (void)::sendto(fd_, datagram.data(), datagram.size(), MSG_NOSIGNAL,
                 reinterpret_cast<const sockaddr*>(peer_), sizeof(sockaddr_in));
}

bool PromptChannel::receive(std::string& line, int timeoutMs) {
  pollfd p{fd_, POLLIN, 0};
  if (::poll(&p, 1, timeoutMs) <= 0) return false;
  char buffer[65536];
  sockaddr_in from{};
  socklen_t len = sizeof from;
  const ssize_t n =
      ::recvfrom(fd_, buffer, sizeof buffer, 0, reinterpret_cast<sockaddr*>(&from), &len);
  if (n < 0) return false;
  if (listening_) {
    std::memcpy(peer_, &from, sizeof from);
    havePeer_ = true;
  }
  line.assign(buffer, size_t(n));
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r'))
    line.pop_back();
  return true;
}

}  // namespace ta::io
