// Fuzz target: the one CSV reader (digitus/common/csv.hpp), with the options its callers use:
// comma with a header, comma with '#' comments (set points, grasp scripts), tab without a
// header (the UCI EMG files). Malformed text must be refused with DataError naming the file
// and the line ("fuzz.csv:<line>[:<column>]: ..."); an accepted table must be consistent
// (a column per cell, lines increasing, cells as numbers either finite or a DataError) and
// read back unchanged after being written out again with every cell quoted (RFC 4180).
#include <cctype>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>

#include "digitus/common/csv.hpp"
#include "digitus/common/error.hpp"
#include "fuzz_support.hpp"

namespace {
using namespace digitus;

void check_message(const DataError& e) {
  const std::string_view m = e.what();
  const std::string_view prefix = "fuzz.csv:";
  DIGITUS_FUZZ_CHECK(m.substr(0, prefix.size()) == prefix);
  // A line number follows, except for a file without any record ("fuzz.csv: empty file").
  DIGITUS_FUZZ_CHECK(m.size() > prefix.size() &&
                     (std::isdigit(static_cast<unsigned char>(m[prefix.size()])) ||
                      m.find("empty file") != std::string_view::npos));
}

void check_row(const csv::Table& t, const csv::Row& r) {
  DIGITUS_FUZZ_CHECK(r.columns.size() == r.cells.size());
  DIGITUS_FUZZ_CHECK(r.line >= 1);
  for (const std::size_t c : r.columns) DIGITUS_FUZZ_CHECK(c >= 1);
  for (std::size_t i = 0; i < r.cells.size(); ++i) {
    try {
      DIGITUS_FUZZ_CHECK(std::isfinite(t.number(r, i)));
    } catch (const DataError& e) {
      check_message(e);
    }
  }
}

std::string quoted(const std::vector<std::string>& cells, char sep) {
  std::string out;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (i) out += sep;
    out += '"';
    for (const char c : cells[i]) {
      if (c == '"') out += '"';
      out += c;
    }
    out += '"';
  }
  return out + "\r\n";
}


void one(std::string_view text, const csv::Options& opt) {
  csv::Table t;
  try {
    t = csv::parse(text, "fuzz.csv", opt);
  } catch (const DataError& e) {
    check_message(e);
    return;
  }
  std::size_t last_line = 0;
  if (opt.header && !t.header.empty()) {
    DIGITUS_FUZZ_CHECK(t.header == t.header_row.cells);
    check_row(t, t.header_row);
    last_line = t.header_row.line;
  }
  for (const csv::Row& r : t.rows) {
    check_row(t, r);
    DIGITUS_FUZZ_CHECK(r.line > last_line);
    last_line = r.line;
  }
  // Written out again, every cell quoted: the same cells.
  std::string again;
  if (opt.header && !t.header.empty()) again += quoted(t.header, opt.separator);
  for (const csv::Row& r : t.rows) again += quoted(r.cells, opt.separator);
  csv::Table back;
  try {
    back = csv::parse(again, "fuzz.csv", opt);
  } catch (const DataError&) {
    fuzz::fail("an accepted table, written out with every cell quoted, does not parse");
  }
  DIGITUS_FUZZ_CHECK(back.header == t.header);
  DIGITUS_FUZZ_CHECK(back.rows.size() == t.rows.size());
  for (std::size_t i = 0; i < t.rows.size(); ++i)
    DIGITUS_FUZZ_CHECK(back.rows[i].cells == t.rows[i].cells);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  csv::Options plain;
  one(text, plain);
  csv::Options commented;
  commented.comments = true;
  one(text, commented);
  csv::Options tab;
  tab.separator = '\t';
  tab.header = false;
  one(text, tab);
  return 0;
}
