#include "digitus/gateway/serial_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "digitus/common/error.hpp"

namespace digitus::gateway {
namespace {
struct BaudEntry {
  int baud;
  speed_t code;
};
constexpr BaudEntry kBauds[] = {{9600, B9600},      {19200, B19200},   {38400, B38400},
                                {57600, B57600},    {115200, B115200}, {230400, B230400},
                                {460800, B460800},  {921600, B921600}, {1000000, B1000000},
                                {2000000, B2000000}};
speed_t baud_code(int baud) noexcept {
  for (const auto& e : kBauds)
    if (e.baud == baud) return e.code;
  return 0;
}
std::string errno_text(int e) { return std::strerror(e); }
int poll_ms(std::uint64_t deadline_ns) noexcept {
  const std::uint64_t now = monotonic_ns();
  if (now >= deadline_ns) return 0;
  // Round up: poll's ms granularity must not end the wait early (the rest is re-polled).
  return static_cast<int>((deadline_ns - now + 999'999) / 1'000'000);
}
}  // namespace

std::uint64_t monotonic_ns() noexcept {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::steady_clock::now().time_since_epoch())
                                        .count());
}

bool baud_supported(int baud) noexcept { return baud_code(baud) != 0; }
const char* supported_bauds() noexcept {
  return "9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600, 1000000, 2000000";
}

void configure_raw(int fd, int baud, const std::string& what) {
  const speed_t code = baud_code(baud);
  if (code == 0)
    throw ConfigError(what + ": baud rate " + std::to_string(baud) +
                      " is not supported; allowed: " + supported_bauds());
  termios t{};
  if (::tcgetattr(fd, &t) != 0)
    throw RunTimeError(what + ": tcgetattr: " + errno_text(errno) + " (not a serial device?)");
  ::cfmakeraw(&t);  // no echo, no canonical mode, no signals, no CR/LF mapping, 8 bit
  t.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS | CSIZE);
  t.c_cflag |= CS8 | CLOCAL | CREAD;                          // 8N1, ignore modem lines
  t.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);  // no software flow control
  t.c_cc[VMIN] = 0;  // read() returns what is there: the deadline lives in poll()
  t.c_cc[VTIME] = 0;
  if (::cfsetispeed(&t, code) != 0 || ::cfsetospeed(&t, code) != 0)
    throw RunTimeError(what + ": cfsetspeed " + std::to_string(baud) + ": " + errno_text(errno));
  if (::tcsetattr(fd, TCSANOW, &t) != 0)
    throw RunTimeError(what + ": tcsetattr: " + errno_text(errno));
  termios back{};
  if (::tcgetattr(fd, &back) != 0 || ::cfgetospeed(&back) != code || ::cfgetispeed(&back) != code)
    throw RunTimeError(what + ": the driver did not take " + std::to_string(baud) +
                       " baud exactly");
  (void)::tcflush(fd, TCIOFLUSH);
}

SerialPort::~SerialPort() { close(); }

void SerialPort::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void SerialPort::open(const std::string& path, int baud) {
  close();
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0)
    throw RunTimeError(
        "serial device '" + path + "': " + errno_text(errno) +
        (errno == EACCES ? " (add the user to the dialout group, docs/hardware.md)" : ""));
  try {
    configure_raw(fd, baud, "serial device '" + path + "'");
  } catch (...) {
    ::close(fd);
    throw;
  }
  fd_ = fd;
  error_[0] = '\0';
}

bool SerialPort::try_open(const std::string& path, int baud) noexcept {
  try {
    open(path, baud);
    return true;
  } catch (const std::exception& e) {
    std::snprintf(error_, sizeof error_, "%s", e.what());
    return false;
  }
}

IoStatus SerialPort::write_all(const std::uint8_t* b, std::size_t n,
                               std::uint64_t deadline_ns) noexcept {
  std::size_t done = 0;
  while (done < n) {
    if (fd_ < 0) return IoStatus::kClosed;
    const ssize_t w = ::write(fd_, b + done, n - done);
    if (w > 0) {
      done += static_cast<std::size_t>(w);
      continue;
    }
    if (w < 0 && errno == EINTR) continue;
    if (w < 0 && errno != EAGAIN) return IoStatus::kClosed;  // EIO, ENXIO, ENODEV: hang-up
    pollfd p{fd_, POLLOUT, 0};
    const int ms = poll_ms(deadline_ns);
    if (ms == 0) return IoStatus::kTimeout;
    if (::poll(&p, 1, ms) < 0 && errno != EINTR) return IoStatus::kClosed;
    if ((p.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0) return IoStatus::kClosed;
  }
  return IoStatus::kOk;
}

IoStatus SerialPort::read_some(std::uint8_t* b, std::size_t cap, std::uint64_t deadline_ns,
                               std::size_t& n) noexcept {
  n = 0;
  for (;;) {
    if (fd_ < 0) return IoStatus::kClosed;
    const ssize_t r = ::read(fd_, b, cap);
    if (r > 0) {
      n = static_cast<std::size_t>(r);
      return IoStatus::kOk;
    }
    if (r < 0 && errno == EINTR) continue;
    // 0 with VMIN = 0 is "nothing there" on a tty; EIO/ENXIO/ENODEV: hang-up or unplugged.
    if (r < 0 && errno != EAGAIN) return IoStatus::kClosed;
    pollfd p{fd_, POLLIN, 0};
    const int ms = poll_ms(deadline_ns);
    if (ms == 0) return IoStatus::kTimeout;
    const int pr = ::poll(&p, 1, ms);
    if (pr < 0 && errno != EINTR) return IoStatus::kClosed;
    if (pr == 0 && monotonic_ns() >= deadline_ns) return IoStatus::kTimeout;
    if ((p.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0) {
      // Hang-up: what is still buffered is delivered first, then the link is gone.
      const ssize_t last = ::read(fd_, b, cap);
      if (last > 0) {
        n = static_cast<std::size_t>(last);
        return IoStatus::kOk;
      }
      return IoStatus::kClosed;
    }
  }
}

std::size_t SerialPort::drain() noexcept {
  std::size_t total = 0;
  std::uint8_t tmp[256];
  for (;;) {
    if (fd_ < 0) return total;
    const ssize_t r = ::read(fd_, tmp, sizeof tmp);
    if (r > 0) {
      total += static_cast<std::size_t>(r);
      continue;
    }
    if (r < 0 && errno == EINTR) continue;
    return total;
  }
}

PtyPair::PtyPair() {
  master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (master_ < 0) throw RunTimeError(std::string("posix_openpt: ") + errno_text(errno));
  char name[128];
  if (::grantpt(master_) != 0 || ::unlockpt(master_) != 0 ||
      ::ptsname_r(master_, name, sizeof name) != 0) {
    const int e = errno;
    ::close(master_);
    throw RunTimeError(std::string("pseudo-terminal: ") + errno_text(e));
  }
  slave_path_ = name;
  // Hold the slave open (raw, so nothing is echoed or translated before the gateway opens
  // it) and make the master non-blocking.
  slave_ = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (slave_ < 0) {
    const int e = errno;
    ::close(master_);
    throw RunTimeError("pseudo-terminal " + slave_path_ + ": " + errno_text(e));
  }
  configure_raw(slave_, 460800, "pseudo-terminal " + slave_path_);
  termios t{};
  if (::tcgetattr(master_, &t) == 0) {
    ::cfmakeraw(&t);
    (void)::tcsetattr(master_, TCSANOW, &t);
  }
  (void)::fcntl(master_, F_SETFL, ::fcntl(master_, F_GETFL) | O_NONBLOCK);
}

PtyPair::~PtyPair() {
  if (slave_ >= 0) ::close(slave_);
  if (master_ >= 0) ::close(master_);
}

}  // namespace digitus::gateway
