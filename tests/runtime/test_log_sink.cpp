// The log sink (nodes/runtime/log_sink.hpp): what a loop writes is queued whole and in order,
// a kDrop sink returns at once while its reader does not read (and says afterwards how much it
// dropped), a kWait sink loses nothing, the writer thread leaves real time, and the stdio
// stream over a sink. The readers here are real pipes and files; a write that waited for the
// reader would hang the test until ctest's timeout.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <dirent.h>
#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include "digitus/node/log_sink.hpp"

using digitus::node::LogSink;

namespace {

struct Pipe {
  int r = -1, w = -1;
  Pipe() {
    int p[2];
    REQUIRE(::pipe(p) == 0);
    r = p[0];
    w = p[1];
  }
  ~Pipe() {
    ::close(r);
    ::close(w);
  }
  // Reads until `until` has been read (inclusive) and at least `min_bytes`; returns it all.
  std::string read_until(const std::string& until, std::size_t min_bytes = 0) const {
    std::string got;
    char buf[65536];
    while (got.size() < min_bytes || got.find(until) == std::string::npos) {
      const ssize_t n = ::read(r, buf, sizeof buf);
      REQUIRE(n > 0);
      got.append(buf, static_cast<std::size_t>(n));
    }
    return got;
  }
};

std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> out;
  std::size_t at = 0;
  for (std::size_t nl; (nl = s.find('\n', at)) != std::string::npos; at = nl + 1)
    out.push_back(s.substr(at, nl - at));
  REQUIRE(at == s.size());  // nothing after the last newline: no line was cut
  return out;
}

// "line <i> " padded with 'x' to `size` bytes including the newline.
std::string payload(int i, std::size_t size) {
  std::string s = "line " + std::to_string(i) + " ";
  s.resize(size - 1, 'x');
  return s + "\n";
}

}  // namespace

TEST_CASE("log sink: lines of several threads arrive whole, each thread's in its order",
          "[log_sink]") {
  std::FILE* f = std::tmpfile();
  REQUIRE(f);
  constexpr int kThreads = 4, kLines = 2000;
  {
    // 1 MiB holds all 8000 lines (< 40 bytes each) even if the writer thread never ran.
    LogSink sink(fileno(f), std::size_t{1} << 20, LogSink::WhenFull::kDrop, "test-log");
    std::vector<std::thread> ts;
    for (int t = 0; t < kThreads; ++t)
      ts.emplace_back([&sink, t] {
        for (int i = 0; i < kLines; ++i) REQUIRE(sink.printf("thread %d line %d end\n", t, i));
      });
    for (auto& t : ts) t.join();
    REQUIRE(sink.flush());
    CHECK(sink.stats().dropped_writes == 0);
    CHECK(sink.stats().written_bytes == sink.stats().queued_bytes);
  }
  std::rewind(f);
  std::string all;
  for (int c; (c = std::fgetc(f)) != EOF;) all.push_back(static_cast<char>(c));
  std::fclose(f);
  const auto lines = split_lines(all);
  REQUIRE(lines.size() == static_cast<std::size_t>(kThreads * kLines));
  std::vector<int> next(kThreads, 0);
  for (const auto& l : lines) {
    int t = -1, i = -1;
    char end[4] = {};
    REQUIRE(std::sscanf(l.c_str(), "thread %d line %d %3s", &t, &i, end) == 3);
    REQUIRE(std::string(end) == "end");
    REQUIRE(t >= 0);
    REQUIRE(t < kThreads);
    CHECK(i == next[static_cast<std::size_t>(t)]);  // in order, none missing, none twice
    next[static_cast<std::size_t>(t)] = i + 1;
  }
}

TEST_CASE(
    "log sink: a kDrop write returns while the reader reads nothing, and the drops are "
    "announced",
    "[log_sink]") {
  Pipe p;
  constexpr std::size_t kLine = 16 * 1024, kRing = 128 * 1024;
  constexpr int kOffered = 40;  // 640 KiB: ten times the pipe, five times the ring
  LogSink sink(p.w, kRing, LogSink::WhenFull::kDrop, "test-log");
  int accepted = 0;
  std::vector<int> accepted_ids;
  for (int i = 0; i < kOffered; ++i) {
    // Would block here (and the test hang) if the write waited for the pipe's reader.
    if (sink.write(payload(i, kLine))) {
      ++accepted;
      accepted_ids.push_back(i);
    }
  }
  const LogSink::Stats s = sink.stats();
  CHECK(accepted < kOffered);  // the pipe (64 KiB) and the ring (128 KiB) cannot hold 640 KiB
  CHECK(s.dropped_writes == static_cast<std::uint64_t>(kOffered - accepted));
  CHECK(s.dropped_bytes == s.dropped_writes * kLine);
  CHECK(s.queued_bytes == static_cast<std::uint64_t>(accepted) * kLine);
  // Now read what was accepted; then the next write fits, after the announcement.
  std::string got = p.read_until("", static_cast<std::size_t>(accepted) * kLine);
  REQUIRE(sink.flush());
  REQUIRE(sink.write("after\n"));
  got += p.read_until("after\n");
  const auto lines = split_lines(got);
  std::vector<int> got_ids;
  std::string note;
  for (const auto& l : lines) {
    if (l.rfind("line ", 0) == 0) {
      REQUIRE(l.size() == kLine - 1);  // whole
      got_ids.push_back(std::stoi(l.substr(5)));
    } else if (l.rfind("log: ", 0) == 0) {
      note = l;
    } else {
      CHECK(l == "after");
    }
  }
  CHECK(got_ids == accepted_ids);
  CHECK(note == "log: " + std::to_string(kOffered - accepted) + " writes (" +
                    std::to_string((kOffered - accepted) * kLine) +
                    " bytes) dropped: the log's reader did not keep up");
  CHECK(lines.back() == "after");
}

TEST_CASE("log sink: a kWait sink waits for room and loses nothing", "[log_sink]") {
  Pipe p;
  constexpr std::size_t kPiece = 4096, kTotal = std::size_t{1} << 20;
  LogSink sink(p.w, 64 * 1024, LogSink::WhenFull::kWait, "test-csv");
  std::string got;
  std::thread reader([&] {
    // Starts late on purpose, so the writer must wait: 1 MiB is more than the ring (64 KiB)
    // and the pipe (64 KiB) together.
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    got = p.read_until("last\n");
  });
  std::string sent;
  for (std::size_t at = 0, i = 0; at < kTotal; at += kPiece, ++i) {
    std::string piece(kPiece, static_cast<char>('a' + i % 26));
    REQUIRE(sink.write(piece));
    sent += piece;
  }
  REQUIRE(sink.write("last\n"));
  sent += "last\n";
  reader.join();
  CHECK(got == sent);
  CHECK(sink.stats().waits >= 1);
  CHECK(sink.stats().dropped_writes == 0);
  CHECK_FALSE(sink.write(std::string(64 * 1024 + 1, 'z')));  // more than the ring: refused
}

TEST_CASE("log sink: printf cuts a long line and keeps it a line", "[log_sink]") {
  Pipe p;
  LogSink sink(p.w, 64 * 1024, LogSink::WhenFull::kDrop, "test-log");
  REQUIRE(sink.printf("%s\n", std::string(3 * LogSink::kMaxLine, 'y').c_str()));
  REQUIRE(sink.printf("next\n"));
  const auto lines = split_lines(p.read_until("next\n"));
  REQUIRE(lines.size() == 2);
  CHECK(lines[0].size() == LogSink::kMaxLine - 2);  // kMaxLine - 1 bytes with the newline
  CHECK(lines[0].substr(lines[0].size() - 3) == "...");
  CHECK(lines[0].substr(0, 10) == std::string(10, 'y'));
  CHECK(lines[1] == "next");
}

TEST_CASE("log sink: the writer thread runs at SCHED_OTHER when a real-time thread makes it",
          "[log_sink][realtime]") {
  bool permitted = false;
  int policy_of_writer = -1;
  std::thread t([&] {
    sched_param sp{};
    sp.sched_priority = 10;
    permitted = ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &sp) == 0;
    if (!permitted) return;
    Pipe p;
    LogSink sink(p.w, 64 * 1024, LogSink::WhenFull::kDrop, "test-rt-log");
    REQUIRE(sink.write("x\n"));
    (void)p.read_until("x\n");  // the writer thread has run (and set its policy) by now
    // Find it by name among this process's threads.
    DIR* d = ::opendir("/proc/self/task");
    REQUIRE(d);
    for (dirent* e; (e = ::readdir(d)) != nullptr;) {
      if (e->d_name[0] == '.') continue;
      std::ifstream comm(std::string("/proc/self/task/") + e->d_name + "/comm");
      std::string name;
      std::getline(comm, name);
      if (name == "test-rt-log") policy_of_writer = ::sched_getscheduler(std::stoi(e->d_name));
    }
    ::closedir(d);
  });
  t.join();
  if (!permitted) {
    WARN("SKIPPED: SCHED_FIFO is not permitted here (not root, no RLIMIT_RTPRIO)");
    return;
  }
  CHECK(policy_of_writer == SCHED_OTHER);
}

TEST_CASE("log sink: a stdio stream over a kWait sink writes every row to the file", "[log_sink]") {
  char path[] = "/tmp/digitus-log-sink-XXXXXX";
  const int fd = ::mkstemp(path);
  REQUIRE(fd >= 0);
  std::string expected;
  {
    LogSink sink(fd, 16 * 1024, LogSink::WhenFull::kWait, "test-csv");
    std::FILE* f = digitus::node::open_sink_stream(sink, 4096);
    for (int i = 0; i < 5000; ++i) {  // ~90 KB through a 16 KiB ring
      std::fprintf(f, "%d,%.3f,row\n", i, i * 0.5);
      char row[64];
      std::snprintf(row, sizeof row, "%d,%.3f,row\n", i, i * 0.5);
      expected += row;
    }
    REQUIRE(std::fclose(f) == 0);
    REQUIRE(sink.flush());
  }
  std::ifstream in(path, std::ios::binary);
  const std::string got((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ::close(fd);
  ::unlink(path);
  CHECK(got == expected);
}
