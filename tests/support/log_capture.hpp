#pragma once
// A temporary file that a node's log lines (flight recorder dumps among them) go to through a
// LogSink, as a node's log does; lines() waits for the sink's writer thread and reads back
// what the file holds. Header-only (digitus_test_support); needs Catch2 and node_runtime.
#include <catch2/catch.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "digitus/node/log_sink.hpp"

namespace digitus::test {

struct LogCapture {
  struct File {
    std::FILE* f = std::tmpfile();
    ~File() {
      if (f) std::fclose(f);
    }
  } file;  // declared first: the sink is destroyed (and flushed) before the file closes
  node::LogSink sink{fileno(file.f), std::size_t{1} << 20, node::LogSink::WhenFull::kDrop,
                     "test-log"};
  std::vector<std::string> lines() {
    std::vector<std::string> out;
    REQUIRE(sink.flush());
    std::FILE* f = file.f;
    std::rewind(f);
    std::string cur;
    for (int c; (c = std::fgetc(f)) != EOF;) {
      if (c == '\n') {
        out.push_back(cur);
        cur.clear();
      } else {
        cur.push_back(static_cast<char>(c));
      }
    }
    if (!cur.empty()) out.push_back(cur);
    std::fseek(f, 0, SEEK_END);
    return out;
  }
};

}  // namespace digitus::test
