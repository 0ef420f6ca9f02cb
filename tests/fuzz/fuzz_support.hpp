#pragma once
// Helpers shared by the fuzz targets (tests/fuzz, docs/testing.md).
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace digitus::fuzz {

/// A finding: print what was violated and abort (libFuzzer saves the input as crash-*).
[[noreturn]] inline void fail(const char* what) {
  std::fprintf(stderr, "fuzz invariant violated: %s\n", what);
  std::fflush(stderr);
  std::abort();
}
#define DIGITUS_FUZZ_CHECK(cond) \
  do {                           \
    if (!(cond)) ::digitus::fuzz::fail(#cond); \
  } while (0)

/// An in-memory file (memfd) whose path "/proc/self/fd/N" the path-based loaders open: the
/// fuzz input is written to it without touching the disk.
class MemFile {
 public:
  MemFile() : fd_(memfd_create("digitus-fuzz", 0)) {
    if (fd_ < 0) fail("memfd_create");
    path_ = "/proc/self/fd/" + std::to_string(fd_);
  }
  ~MemFile() { ::close(fd_); }
  MemFile(const MemFile&) = delete;
  MemFile& operator=(const MemFile&) = delete;
  /// Replaces the contents; returns the path.
  const std::string& write(const std::uint8_t* data, std::size_t size) {
    if (::ftruncate(fd_, 0) != 0) fail("ftruncate");
    std::size_t done = 0;
    while (done < size) {
      const ssize_t n = ::pwrite(fd_, data + done, size - done, static_cast<off_t>(done));
      if (n <= 0) fail("pwrite");
      done += static_cast<std::size_t>(n);
    }
    return path_;
  }

 private:
  int fd_;
  std::string path_;
};

}  // namespace digitus::fuzz
