#include "io/stream_transport.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "core/error.hpp"
#include "io/device_transports.hpp"
#include "io/system_error.hpp"

namespace ta::io {

uint16_t boundPort(int fd) {
  sockaddr_in sa{};
  socklen_t len = sizeof sa;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&sa), &len) != 0) return 0;
  return ntohs(sa.sin_port);
}

namespace {

// Owns a file descriptor.
struct Fd {
  int fd = -1;
  Fd() = default;
  explicit Fd(int f) : fd(f) {}
  Fd(Fd&& o) noexcept : fd(o.fd) { o.fd = -1; }
  Fd& operator=(Fd&& o) noexcept {
    if (this != &o) {
      reset();
      fd = o.fd;
      o.fd = -1;
    }
    return *this;
  }
  ~Fd() { reset(); }
  void reset() {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
  explicit operator bool() const { return fd >= 0; }
};

sockaddr_in toSockaddr(const StreamAddress& a) {
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(a.port);
  const std::string host = a.host == "localhost" ? "127.0.0.1" : a.host;
  if (inet_pton(AF_INET, host.c_str(), &sa.sin_addr) != 1)
    throw InputError(a.toString(), "an IPv4 address such as 127.0.0.1 or localhost");
  return sa;
}

void setNonBlocking(int fd) {
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
}

// poll() on one or two descriptors; returns the revents.
int waitReadable(int fd, int timeoutMs) {
  pollfd p{fd, POLLIN, 0};
  const int r = ::poll(&p, 1, timeoutMs);
  if (r < 0 && errno != EINTR) throw systemError("poll");
  return r > 0 ? p.revents : 0;
}

class UdpReceiver final : public FrameReceiver {
 public:
  explicit UdpReceiver(const StreamAddress& a) : address_(a), buffer_(kMaxFrameBytes + 1) {
    sockaddr_in sa = toSockaddr(a);
    sock_ = Fd(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0));
    if (!sock_) throw systemError("socket");
    // A large kernel buffer rides out scheduling hiccups at high frame rates.
    int size = 4 << 20;
    ::setsockopt(sock_.fd, SOL_SOCKET, SO_RCVBUF, &size, sizeof size);
    if (::bind(sock_.fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa) != 0)
      throw systemError("cannot listen on " + a.toString());
    setNonBlocking(sock_.fd);
    port_ = boundPort(sock_.fd);
  }

  bool receive(std::vector<ReceivedFrame>& out, int timeoutMs) override {
    if (!waitReadable(sock_.fd, timeoutMs)) return true;
    std::vector<Frame> frames;
    // At most kBatch datagrams per call, so a receiver that fell behind still hands frames on
    // promptly (and their latency is measured from when they were read, not queued behind others).
    constexpr int kBatch = 32;
    for (int k = 0; k < kBatch; ++k) {
      const ssize_t n = ::recv(sock_.fd, buffer_.data(), buffer_.size(), MSG_TRUNC);
      if (n < 0) {
        if (errno == EINTR) continue;
        if (errno == EAGAIN || errno == EWOULDBLOCK) break;
        throw systemError("recv on " + address_.toString());
      }
      const auto arrival = std::chrono::steady_clock::now();
      // MSG_TRUNC reports the real size: an over-long datagram was cut, which the decoder counts.
      const size_t got = std::min(size_t(n), buffer_.size());
      frames.clear();
      decoder_.feedDatagram({buffer_.data(), got}, frames);
      for (Frame& f : frames)
        out.push_back({std::move(f), arrival});
    }
    return true;
  }
  StreamStats stats() const override { return decoder_.stats(); }
  uint16_t port() const override { return port_; }
  std::string describe() const override {
    return "udp://" + address_.host + ":" + std::to_string(port_);
  }

 private:
  StreamAddress address_;
  Fd sock_;
  uint16_t port_ = 0;
  std::vector<uint8_t> buffer_;
  FrameDecoder decoder_;
};

class TcpReceiver final : public FrameReceiver {
 public:
  explicit TcpReceiver(const StreamAddress& a) : address_(a), buffer_(8192) {
    sockaddr_in sa = toSockaddr(a);
    listen_ = Fd(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0));
    if (!listen_) throw systemError("socket");
    int one = 1;
    ::setsockopt(listen_.fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (::bind(listen_.fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa) != 0)
      throw systemError("cannot listen on " + a.toString());
    if (::listen(listen_.fd, 4) != 0) throw systemError("listen on " + a.toString());
    setNonBlocking(listen_.fd);
    port_ = boundPort(listen_.fd);
  }

  bool receive(std::vector<ReceivedFrame>& out, int timeoutMs) override {
    if (!client_) {
      if (!waitReadable(listen_.fd, timeoutMs)) return true;
      Fd c(::accept4(listen_.fd, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK));
      if (!c) return true;  // the client went away before accept: keep listening
      int one = 1;
      ::setsockopt(c.fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
      client_ = std::move(c);
      ++connections_;
      timeoutMs = 0;
    }
    if (!waitReadable(client_.fd, timeoutMs)) return true;
    std::vector<Frame> frames;
    // A few reads per call (like the UDP batch bound): a fast sender cannot make one call
    // swallow the whole stream, so latency is measured per read.
    for (int k = 0; k < 4; ++k) {
      const ssize_t n = ::recv(client_.fd, buffer_.data(), buffer_.size(), 0);
      if (n < 0) {
        if (errno == EINTR) continue;
        if (errno == EAGAIN || errno == EWOULDBLOCK) break;
        closeClient();  // reset by peer: same as a close
        break;
      }
      if (n == 0) {
        closeClient();
        break;
      }
      const auto arrival = std::chrono::steady_clock::now();
      frames.clear();
      decoder_.feed({buffer_.data(), size_t(n)}, frames);
      for (Frame& f : frames)
        out.push_back({std::move(f), arrival});
    }
    return true;
  }
  StreamStats stats() const override { return decoder_.stats(); }
  uint16_t port() const override { return port_; }
  int connections() const override { return connections_; }
  std::string describe() const override {
    return "tcp://" + address_.host + ":" + std::to_string(port_);
  }

 private:
  void closeClient() {
    decoder_.endOfStream();  // a partial frame left behind is truncated
    client_.reset();
  }

  StreamAddress address_;
  Fd listen_, client_;
  uint16_t port_ = 0;
  int connections_ = 0;
  std::vector<uint8_t> buffer_;
  FrameDecoder decoder_;
};

class StdinReceiver final : public FrameReceiver {
 public:
  StdinReceiver() : buffer_(8192) {}
  bool receive(std::vector<ReceivedFrame>& out, int timeoutMs) override {
    if (eof_) return false;
    if (!waitReadable(0, timeoutMs)) return true;
    const ssize_t n = ::read(0, buffer_.data(), buffer_.size());
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) return true;
      throw systemError("read stdin");
    }
    std::vector<Frame> frames;
    if (n == 0) {
      decoder_.endOfStream(frames);
      eof_ = true;
    } else {
      decoder_.feed({buffer_.data(), size_t(n)}, frames);
    }
    const auto arrival = std::chrono::steady_clock::now();
    for (Frame& f : frames)
      out.push_back({std::move(f), arrival});
    return !eof_ || !frames.empty();
  }
  StreamStats stats() const override { return decoder_.stats(); }
  std::string describe() const override { return "stdin (text frames)"; }

 private:
  std::vector<char> buffer_;
  TextFrameDecoder decoder_;
  bool eof_ = false;
};

class SocketSender final : public FrameSender {
 public:
  SocketSender(const StreamAddress& a, std::chrono::milliseconds connectTimeout) : address_(a) {
    sockaddr_in sa = toSockaddr(a);
    const bool tcp = a.kind == StreamAddress::Kind::Tcp;
    const auto deadline = std::chrono::steady_clock::now() + connectTimeout;
    for (;;) {
      sock_ = Fd(::socket(AF_INET, (tcp ? SOCK_STREAM : SOCK_DGRAM) | SOCK_CLOEXEC, 0));
      if (!sock_) throw systemError("socket");
      if (::connect(sock_.fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa) == 0) break;
      if (!tcp || std::chrono::steady_clock::now() >= deadline)
        throw systemError("cannot connect to " + a.toString());
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (tcp) {
      int one = 1;
      ::setsockopt(sock_.fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    } else {
      int size = 1 << 20;
      ::setsockopt(sock_.fd, SOL_SOCKET, SO_SNDBUF, &size, sizeof size);
    }
  }
  void send(const Frame& frame) override {
    bytes_.clear();
    encodeFrame(frame, bytes_);
    sendRaw(bytes_);
  }
  void sendRaw(const std::vector<uint8_t>& bytes) override {
    size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::send(sock_.fd, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
      if (n < 0) {
        if (errno == EINTR) continue;
        // UDP to a port nobody listens on reports ECONNREFUSED: a live receiver may come later.
        if (address_.kind == StreamAddress::Kind::Udp &&
            (errno == ECONNREFUSED || errno == ENOBUFS || errno == EAGAIN))
          return;
        throw systemError("send to " + address_.toString());
      }
      done += size_t(n);
      if (address_.kind == StreamAddress::Kind::Udp) return;  // a datagram goes whole or not at all
    }
  }

 private:
  StreamAddress address_;
  Fd sock_;
  std::vector<uint8_t> bytes_;
};

class StdoutSender final : public FrameSender {
 public:
  void send(const Frame& frame) override { write(encodeFrameText(frame)); }
  void sendRaw(const std::vector<uint8_t>& bytes) override {
    write(std::string(bytes.begin(), bytes.end()));
  }

 private:
  void write(const std::string& s) {
    size_t done = 0;
    while (done < s.size()) {
      const ssize_t n = ::write(1, s.data() + done, s.size() - done);
      if (n < 0) {
        if (errno == EINTR) continue;
        throw systemError("write stdout");
      }
      done += size_t(n);
    }
  }
};

}  // namespace

namespace {

uint16_t parsePort(const std::string& text, const std::string& port) {
  int value = 0;
  for (char c : port) {
    if (c < '0' || c > '9' || value > 65535)
      throw InputError(text, "a port number 0..65535, got '" + port + "'");
    value = value * 10 + (c - '0');
  }
  if (value > 65535 || port.empty())
    throw InputError(text, "a port number 0..65535, got '" + port + "'");
  return uint16_t(value);
}

int parseCount(const std::string& text, const std::string& key, const std::string& value, int lo,
               int hi) {
  int64_t v = 0;
  for (char c : value) {
    if (c < '0' || c > '9' || v > hi) v = int64_t(hi) + 1;
    if (v <= hi) v = v * 10 + (c - '0');
  }
  if (value.empty() || v < lo || v > hi)
    throw InputError(text, key + "= an integer " + std::to_string(lo) + ".." + std::to_string(hi) +
                               ", got '" + value + "'");
  return int(v);
}

// serial://DEVICE?baud=N&format=F&accel=K and pty://LINK (the same options).
void parseDevice(const std::string& text, const std::string& rest, StreamAddress& a) {
  const auto query = rest.find('?');
  a.device = rest.substr(0, query);
  if (a.device.empty() || a.device[0] != '/')
    throw InputError(text, "an absolute device path after serial:// (serial:///dev/ttyACM0)");
  if (query == std::string::npos) return;
  std::string q = rest.substr(query + 1);
  while (!q.empty()) {
    const auto amp = q.find('&');
    const std::string item = q.substr(0, amp);
    q = amp == std::string::npos ? "" : q.substr(amp + 1);
    const auto eq = item.find('=');
    const std::string key = item.substr(0, eq),
                      value = eq == std::string::npos ? "" : item.substr(eq + 1);
    if (key == "baud")
      a.baud = parseCount(text, "baud", value, 50, 4000000);
    else if (key == "accel")
      a.accelValues = parseCount(text, "accel", value, 0, 3);
    else if (key == "format" && (value == "auto" || value == "binary" || value == "text"))
      a.format = value == "auto"     ? StreamAddress::Format::Auto
                 : value == "binary" ? StreamAddress::Format::Binary
                                     : StreamAddress::Format::Text;
    else
      throw InputError(text,
                       "options baud=N, format=auto|binary|text, accel=0..3; got '" + item + "'");
  }
}

// osc.udp://HOST:PORT[?accel=K]
void parseHostPort(const std::string& text, const std::string& kind, std::string rest,
                   StreamAddress& a) {
  if (const auto query = rest.find('?'); query != std::string::npos) {
    const std::string item = rest.substr(query + 1);
    rest = rest.substr(0, query);
    if (item.rfind("accel=", 0) != 0 || kind != "osc.udp")
      throw InputError(text, "the option accel=0..3 (OSC only), got '" + item + "'");
    a.accelValues = parseCount(text, "accel", item.substr(6), 0, 3);
  }
  const auto colon = rest.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == rest.size())
    throw InputError(text, "HOST:PORT after " + kind + "://, e.g. 127.0.0.1:9750");
  a.host = rest.substr(0, colon);
  a.port = parsePort(text, rest.substr(colon + 1));
  toSockaddr(a);  // validates the host now, with the address in the message
}

}  // namespace

StreamAddress StreamAddress::parse(const std::string& text) {
  StreamAddress a;
  if (text == "-" || text == "stdio" || text == "stdin" || text == "stdout") return a;
  const auto scheme = text.find("://");
  const std::string expected =
      "a stream address: udp://HOST:PORT, tcp://HOST:PORT, serial://DEVICE, osc.udp://HOST:PORT, "
      "pty://LINK or stdio";
  if (scheme == std::string::npos) throw InputError(text, expected);
  const std::string kind = text.substr(0, scheme);
  const std::string rest = text.substr(scheme + 3);
  if (kind == "udp")
    a.kind = Kind::Udp;
  else if (kind == "tcp")
    a.kind = Kind::Tcp;
  else if (kind == "osc.udp")
    a.kind = Kind::Osc;
  else if (kind == "serial" || kind == "pty")
    a.kind = kind == "serial" ? Kind::Serial : Kind::Pty;
  else
    throw InputError(text, "scheme udp://, tcp://, serial://, osc.udp:// or pty:// (or stdio)");
  if (a.kind == Kind::Serial || a.kind == Kind::Pty)
    parseDevice(text, rest, a);
  else
    parseHostPort(text, kind, rest, a);
  return a;
}

std::string StreamAddress::toString() const {
  switch (kind) {
    case Kind::Udp:
      return "udp://" + host + ":" + std::to_string(port);
    case Kind::Tcp:
      return "tcp://" + host + ":" + std::to_string(port);
    case Kind::Osc:
      return "osc.udp://" + host + ":" + std::to_string(port);
    case Kind::Serial:
      return "serial://" + device + "?baud=" + std::to_string(baud);
    case Kind::Pty:
      return "pty://" + device;
    case Kind::Stdio:
      break;
  }
  return "stdio";
}

std::unique_ptr<FrameReceiver> FrameReceiver::open(const StreamAddress& address) {
  switch (address.kind) {
    case StreamAddress::Kind::Udp:
      return std::make_unique<UdpReceiver>(address);
    case StreamAddress::Kind::Tcp:
      return std::make_unique<TcpReceiver>(address);
    case StreamAddress::Kind::Serial:
      return openSerialReceiver(address);
    case StreamAddress::Kind::Osc:
      return openOscReceiver(address);
    case StreamAddress::Kind::Pty:
      throw InputError(address.toString(),
                       "a receiving address (pty:// only sends; the "
                       "recorder reads serial://LINK)");
    case StreamAddress::Kind::Stdio:
      break;
  }
  return std::make_unique<StdinReceiver>();
}

std::unique_ptr<FrameSender> FrameSender::open(const StreamAddress& address,
                                               std::chrono::milliseconds connectTimeout) {
  if (address.kind == StreamAddress::Kind::Stdio) return std::make_unique<StdoutSender>();
  if (address.kind == StreamAddress::Kind::Serial || address.kind == StreamAddress::Kind::Pty)
    return openSerialSender(address);
  if (address.kind == StreamAddress::Kind::Osc) return openOscSender(address);
  return std::make_unique<SocketSender>(address, connectTimeout);
}

}  // namespace ta::io
