#pragma once
// A raw serial port over termios (8N1, no flow control, no line discipline) at an exact baud
// rate, with non-blocking reads bounded by a deadline, and a pseudo-terminal pair for the hand
// emulator and the tests. Opening throws (RunTimeError naming the device and errno; a baud
// rate the code does not support is a ConfigError); read/write never throw nor allocate.
#include <cstddef>
#include <cstdint>
#include <string>

namespace digitus::gateway {

/// Baud rates the port sets exactly (termios B-constants): the Ability Hand's 460800 (UART),
/// 921600 and 1000000 (RS485), and the common lower ones.
bool baud_supported(int baud) noexcept;
/// For messages: "9600, 19200, ..., 1000000".
const char* supported_bauds() noexcept;

/// Puts fd in raw mode at `baud` (8N1, CLOCAL, CREAD, no flow control, VMIN = VTIME = 0) and
/// reads the speed back. Throws ConfigError (unsupported baud) or RunTimeError (tcsetattr,
/// a speed the driver did not take exactly).
void configure_raw(int fd, int baud, const std::string& what);

/// Result of one bounded read.
enum class [[nodiscard]] IoStatus : std::uint8_t{
    kOk,       ///< bytes read (n > 0)
    kTimeout,  ///< the deadline passed with nothing to read
    kClosed    ///< hang-up or an error: the link is gone (close and reopen)
};

class SerialPort {
 public:
  SerialPort() = default;
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  /// Opens `path` non-blocking, raw at `baud`. Throws as configure_raw, or RunTimeError when
  /// the device cannot be opened.
  void open(const std::string& path, int baud);
  /// As open(), but returns false (errno text in error()) instead of throwing on a device
  /// that is absent or refuses (a reconnect attempt).
  bool try_open(const std::string& path, int baud) noexcept;
  void close() noexcept;
  [[nodiscard]] bool is_open() const noexcept { return fd_ >= 0; }
  [[nodiscard]] int fd() const noexcept { return fd_; }
  [[nodiscard]] const char* error() const noexcept { return error_; }

  /// Writes all n bytes, waiting (poll) until deadline_ns (CLOCK_MONOTONIC, node::now_ns).
  IoStatus write_all(const std::uint8_t* b, std::size_t n, std::uint64_t deadline_ns) noexcept;
  /// Reads what is there, or waits for bytes until deadline_ns. n: bytes read.
  IoStatus read_some(std::uint8_t* b, std::size_t cap, std::uint64_t deadline_ns,
                     std::size_t& n) noexcept;
  /// Reads and discards every byte already received; returns how many (a late reply).
  std::size_t drain() noexcept;

 private:
  int fd_ = -1;
  char error_[160] = {};
};

/// A pseudo-terminal: the master side (the emulated hand) and the slave's path (the device the
/// gateway opens). The slave is kept open here too so that the master never reads EIO while
/// the gateway reconnects. Throws RunTimeError.
class PtyPair {
 public:
  PtyPair();
  ~PtyPair();
  PtyPair(const PtyPair&) = delete;
  PtyPair& operator=(const PtyPair&) = delete;
  [[nodiscard]] int master() const noexcept { return master_; }
  [[nodiscard]] const std::string& slave_path() const noexcept { return slave_path_; }

 private:
  int master_ = -1;
  int slave_ = -1;
  std::string slave_path_;
};

/// CLOCK_MONOTONIC in ns (the same clock as node::now_ns).
std::uint64_t monotonic_ns() noexcept;

}  // namespace digitus::gateway
