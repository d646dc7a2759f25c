// Serial ports (docs/recording.md#serial): libserialport opens and configures real ports (USB CDC
// boards, FTDI adapters); a pseudo-terminal, which libserialport refuses because it looks its
// metadata up in sysfs, is opened through termios directly. Either way the bytes are read from the
// port's descriptor with poll(), and decoded as binary frames, text frames or lines of values.
#include <fcntl.h>
#include <libserialport.h>
#include <poll.h>
#include <pty.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <string_view>
#include <thread>

#include "core/error.hpp"
#include "core/live/values_line.hpp"
#include "io/device_transports.hpp"
#include "io/system_error.hpp"

namespace ta::io {
namespace {

using Clock = std::chrono::steady_clock;

speed_t termiosSpeed(int baud, const std::string& device) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 921600:
      return B921600;
    case 1000000:
      return B1000000;
    case 2000000:
      return B2000000;
    default:
      break;
  }
  throw InputError(device, "a standard baud rate (9600 .. 2000000), got " + std::to_string(baud));
}

// Raw 8N1 without flow control, through termios.
void makeRaw(int fd, int baud, const std::string& device) {
  termios t{};
  if (::tcgetattr(fd, &t) != 0) throw systemError("cannot configure " + device);
  ::cfmakeraw(&t);
  const speed_t speed = termiosSpeed(baud, device);
  ::cfsetispeed(&t, speed);
  ::cfsetospeed(&t, speed);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  if (::tcsetattr(fd, TCSANOW, &t) != 0) throw systemError("cannot configure " + device);
}

// An open port: libserialport's handle when it took the device, else a termios descriptor.
class Port {
 public:
  Port() = default;
  Port(const Port&) = delete;
  Port& operator=(const Port&) = delete;
  ~Port() { close(); }

  // Opens `device` at `baud`; false with `error` set when it cannot (missing, busy, not a tty).
  bool open(const std::string& device, int baud, std::string& error) {
    close();
    if (openWithLibserialport(device, baud)) return true;
    fd_ = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) {
      error = "cannot open serial port " + device + ": " + std::strerror(errno);
      return false;
    }
    if (!::isatty(fd_)) {
      error = device + " is not a serial port (not a terminal device)";
      close();
      return false;
    }
    makeRaw(fd_, baud, device);
    ::tcflush(fd_, TCIOFLUSH);  // bytes queued before we opened belong to no one
    return true;
  }
  void close() {
    if (port_) {
      sp_close(port_);
      sp_free_port(port_);
      port_ = nullptr;
      fd_ = -1;
    } else if (fd_ >= 0) {
      ::close(fd_);
      fd_ = -1;
    }
  }
  int fd() const { return fd_; }
  bool isOpen() const { return fd_ >= 0; }

 private:
  bool openWithLibserialport(const std::string& device, int baud) {
    sp_port* port = nullptr;
    if (sp_get_port_by_name(device.c_str(), &port) != SP_OK) return false;
    if (sp_open(port, SP_MODE_READ_WRITE) != SP_OK || sp_set_baudrate(port, baud) != SP_OK ||
        sp_set_bits(port, 8) != SP_OK || sp_set_parity(port, SP_PARITY_NONE) != SP_OK ||
        sp_set_stopbits(port, 1) != SP_OK ||
        sp_set_flowcontrol(port, SP_FLOWCONTROL_NONE) != SP_OK ||
        sp_get_port_handle(port, &fd_) != SP_OK) {
      sp_close(port);
      sp_free_port(port);
      fd_ = -1;
      return false;
    }
    sp_flush(port, SP_BUF_BOTH);
    port_ = port;
    return true;
  }

  sp_port* port_ = nullptr;
  int fd_ = -1;
};

class SerialReceiver final : public FrameReceiver {
 public:
  explicit SerialReceiver(const StreamAddress& a)
      : address_(a), format_(a.format), buffer_(8192), start_(Clock::now()) {
    std::string error;
    if (!port_.open(a.device, a.baud, error)) throw std::runtime_error(error);
  }

  bool receive(std::vector<ReceivedFrame>& out, int timeoutMs) override {
    if (!port_.isOpen()) {
      reopen(timeoutMs);
      if (!port_.isOpen()) return true;
      timeoutMs = 0;
    }
    pollfd p{port_.fd(), POLLIN, 0};
    const int r = ::poll(&p, 1, timeoutMs);
    if (r < 0 && errno != EINTR) throw systemError("poll " + address_.device);
    if (r <= 0) return true;
    for (int k = 0; k < 8; ++k) {
      const ssize_t n = ::read(port_.fd(), buffer_.data(), buffer_.size());
      // A raw terminal (VMIN = VTIME = 0) reads 0 bytes when nothing is waiting.
      if (n == 0 || (n < 0 && (errno == EAGAIN || errno == EINTR))) break;
      if (n < 0) {  // EIO / ENXIO: the device went away (unplugged, the pty's other side closed)
        disconnect();
        return true;
      }
      feed({buffer_.data(), size_t(n)}, Clock::now(), out);
    }
    if (p.revents & (POLLHUP | POLLERR)) disconnect();
    return true;
  }
  StreamStats stats() const override {
    return format_ == StreamAddress::Format::Binary ? binary_.stats() : textStats_;
  }
  std::string describe() const override {
    return "serial " + address_.device + " at " + std::to_string(address_.baud) + " baud";
  }
  bool connected() const override { return port_.isOpen(); }

 private:
  void disconnect() {
    binary_.endOfStream();
    port_.close();
    lastTry_ = Clock::now();
  }
  void reopen(int timeoutMs) {
    const auto now = Clock::now();
    if (now - lastTry_ < std::chrono::milliseconds(250)) {
      if (timeoutMs != 0)
        std::this_thread::sleep_for(
            std::chrono::milliseconds(timeoutMs < 0 ? 50 : std::min(timeoutMs, 50)));
      return;
    }
    lastTry_ = now;
    std::string error;
    if (port_.open(address_.device, address_.baud, error)) {
      partial_.clear();
      ++connections_;
    }
  }

  void feed(std::string_view bytes, Clock::time_point arrival, std::vector<ReceivedFrame>& out) {
    if (format_ == StreamAddress::Format::Auto) {
      pending_ += bytes;
      if (pending_.find("TAF1") != std::string::npos)
        format_ = StreamAddress::Format::Binary;
      else if (pending_.find('\n') != std::string::npos || pending_.size() > 512)
        format_ = StreamAddress::Format::Text;
      else
        return;
      bytes = pending_;
    }
    frames_.clear();
    if (format_ == StreamAddress::Format::Binary)
      binary_.feed({reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()}, frames_);
    else
      feedText(bytes, arrival);
    for (Frame& f : frames_)
      out.push_back({std::move(f), arrival});
    pending_.clear();
  }

  void feedText(std::string_view bytes, Clock::time_point arrival) {
    textStats_.bytes += bytes.size();
    for (char c : bytes) {
      if (c != '\n') {
        if (partial_.size() < TextFrameDecoder::kMaxTextLine) partial_.push_back(c);
        continue;
      }
      parseLine(partial_, arrival);
      partial_.clear();
    }
  }

  void parseLine(std::string_view line, Clock::time_point arrival) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' '))
      line.remove_suffix(1);
    if (line.empty() || line[0] == '#') return;
    Frame f;
    if (line[0] == 'F' || line[0] == 'E') {
      if (!parseFrameText(line, f)) {
        ++textStats_.malformed;
        return;
      }
    } else {
      if (!parseValuesLine(line, std::max(address_.accelValues, 0), f)) {
        ++textStats_.malformed;
        return;
      }
      // Plain lines carry no sequence or clock: numbered here, stamped with their arrival.
      f.sequence = valuesSeq_++;
      f.flags = f.sequence == 0 ? kFrameFlagRestart : 0;
      f.timestampUs =
          uint64_t(std::chrono::duration_cast<std::chrono::microseconds>(arrival - start_).count());
    }
    if (tracker_.accept(f, textStats_)) {
      ++textStats_.frames;
      frames_.push_back(std::move(f));
    }
  }

  StreamAddress address_;
  StreamAddress::Format format_;
  Port port_;
  std::vector<char> buffer_;
  std::string pending_, partial_;
  std::vector<Frame> frames_;
  FrameDecoder binary_;
  StreamStats textStats_;
  SequenceTracker tracker_;
  uint32_t valuesSeq_ = 0;
  Clock::time_point start_, lastTry_{};
  int connections_ = 1;
};

// Writes frames to a descriptor: a serial port, or the master side of a pseudo-terminal. A slow
// reader holds the sender back (the port's buffer fills, the write waits), so nothing is lost
// while the reader is merely late (descheduled, committing a trial). A port nobody reads for
// kNobodyReads (no recorder running) drops whole frames, as a board's USB buffer would, rather
// than blocking the sender: the receiver counts them as missing.
class DeviceSender final : public FrameSender {
 public:
  explicit DeviceSender(const StreamAddress& a) : address_(a) {
    if (a.kind == StreamAddress::Kind::Pty)
      openPty();
    else {
      std::string error;
      if (!port_.open(a.device, a.baud, error)) throw std::runtime_error(error);
      fd_ = port_.fd();
    }
  }
  ~DeviceSender() override {
    if (a_pty()) {
      ::unlink(address_.device.c_str());
      ::close(master_);
      ::close(slave_);
    }
  }
  void send(const Frame& frame) override {
    if (address_.format == StreamAddress::Format::Text) {
      const std::string line = encodeFrameText(frame);
      write(line.data(), line.size());
    } else {
      bytes_.clear();
      encodeFrame(frame, bytes_);
      write(bytes_.data(), bytes_.size());
    }
  }
  void sendRaw(const std::vector<uint8_t>& bytes) override { write(bytes.data(), bytes.size()); }

 private:
  bool a_pty() const { return master_ >= 0; }
  void openPty() {
    char name[256] = {0};
    if (::openpty(&master_, &slave_, name, nullptr, nullptr) != 0) throw systemError("openpty");
    ::fcntl(master_, F_SETFD, FD_CLOEXEC);
    ::fcntl(slave_, F_SETFD, FD_CLOEXEC);
    makeRaw(slave_, address_.baud, name);  // no echo, no line editing: bytes pass unchanged
    ::fcntl(master_, F_SETFL, ::fcntl(master_, F_GETFL) | O_NONBLOCK);
    struct stat st {};
    if (::lstat(address_.device.c_str(), &st) == 0) {
      if (!S_ISLNK(st.st_mode))
        throw InputError(address_.toString(), "a path that is free or a symlink (it is replaced)");
      ::unlink(address_.device.c_str());
    }
    if (::symlink(name, address_.device.c_str()) != 0)
      throw systemError("cannot link " + address_.device + " to " + name);
    fd_ = master_;
  }
  static constexpr std::chrono::milliseconds kNobodyReads{2000};

  // All of it, waiting for a slow reader; once a write has waited kNobodyReads in vain, later
  // frames are dropped whole until the port takes bytes again. A frame cut short by that wait is
  // counted by the receiver as truncated, never mistaken for another.
  void write(const void* data, size_t size) {
    if (abandoned_) {
      pollfd w{fd_, POLLOUT, 0};
      if (::poll(&w, 1, 0) <= 0 || !(w.revents & POLLOUT)) return;  // still nobody reads: drop
      abandoned_ = false;
    }
    const char* p = static_cast<const char*>(data);
    size_t done = 0;
    const auto deadline = Clock::now() + kNobodyReads;
    while (done < size) {
      const ssize_t n = ::write(fd_, p + done, size - done);
      if (n > 0) {
        done += size_t(n);
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && errno != EAGAIN && errno != EIO) throw systemError("write " + address_.device);
      if (Clock::now() > deadline) {
        abandoned_ = true;
        return;
      }
      pollfd w{fd_, POLLOUT, 0};
      ::poll(&w, 1, 5);
    }
  }

  StreamAddress address_;
  Port port_;
  int fd_ = -1, master_ = -1, slave_ = -1;
  bool abandoned_ = false;  // a write waited kNobodyReads in vain
  std::vector<uint8_t> bytes_;
};

}  // namespace

std::unique_ptr<FrameReceiver> openSerialReceiver(const StreamAddress& address) {
  return std::make_unique<SerialReceiver>(address);
}

std::unique_ptr<FrameSender> openSerialSender(const StreamAddress& address) {
  return std::make_unique<DeviceSender>(address);
}

}  // namespace ta::io
