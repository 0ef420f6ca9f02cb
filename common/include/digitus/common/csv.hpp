#pragma once
// The one CSV reader of Digitus: every CSV file a tool or node reads (identification data, EMG
// recordings, set points, grasp scripts, plant logs) goes through it.
// Format: RFC 4180 (https://www.rfc-editor.org/rfc/rfc4180): fields separated by a comma (or
// the separator asked for), a field may be quoted with '"' and then hold the separator, line
// breaks and "" for a quote; records end with LF or CRLF; plus what spreadsheet programs
// write: a UTF-8 byte-order mark at the start, which is skipped. Blank lines are skipped;
// optionally '#' starts a comment to the end of the line (outside quotes). Unquoted fields are
// trimmed of spaces and tabs.
// Errors are DataError "FILE:LINE:COLUMN: what", with invisible characters shown as \xNN.
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "digitus/common/error.hpp"

namespace digitus::csv {

struct Options {
  char separator = ',';
  bool comments = false;  ///< '#' outside quotes starts a comment
  bool header = true;     ///< the first record is the header
};

/// A text shown in a message: printable ASCII as is, anything else as \xNN.
inline std::string visible(std::string_view s) {
  static const char* const kHex = "0123456789ABCDEF";
  std::string out;
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c >= 0x20 && c < 0x7F) {
      out += ch;
    } else {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 0xF];
    }
  }
  return out;
}

/// One record: its cells, where it starts (1-based line) and where each cell starts (1-based
/// column, in characters of its line).
struct Row {
  std::size_t line = 0;
  std::vector<std::string> cells;
  std::vector<std::size_t> columns;
};

class Table {
 public:
  std::string where;  ///< the file name (or what the text is) for messages
  std::vector<std::string> header;
  Row header_row;
  std::vector<Row> rows;

  /// "where:line:column: what" (column 0: the line only).
  [[nodiscard]] std::string at(std::size_t line, std::size_t column) const {
    return where + ":" + std::to_string(line) +
           (column > 0 ? ":" + std::to_string(column) : std::string()) + ": ";
  }
  [[noreturn]] void fail(const Row& r, std::size_t cell, const std::string& what) const {
    const std::size_t col = cell < r.columns.size() ? r.columns[cell] : 0;
    throw DataError(at(r.line, col) + what);
  }
  /// Index of the header column `name`; DataError naming the role and the columns present.
  [[nodiscard]] std::size_t column(std::string_view name, std::string_view role = {}) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    std::string have;
    for (const auto& h : header) have += (have.empty() ? "" : ",") + visible(h);
    throw DataError(at(header_row.line, 0) + "the header has no column '" + std::string(name) +
                    "'" + (role.empty() ? "" : " (" + std::string(role) + ")") +
                    "; columns found: " + have);
  }
  /// The name of column i for messages ("column 'u' (field 2)").
  [[nodiscard]] std::string name(std::size_t i) const {
    return i < header.size() ? "column '" + visible(header[i]) + "' (field " + std::to_string(i + 1) + ")"
                             : "field " + std::to_string(i + 1);
  }
  /// Requires exactly `n` cells (or at least, when `at_least`).
  void require_cells(const Row& r, std::size_t n, bool at_least = false) const {
    if (r.cells.size() == n || (at_least && r.cells.size() > n)) return;
    const bool short_row = r.cells.size() < n;
    throw DataError(at(r.line, 0) + "row has " + std::to_string(r.cells.size()) + " fields, " +
                    (at_least ? "at least " : "") + std::to_string(n) + " wanted" +
                    (header.empty() ? std::string()
                                    : " (the header has " + std::to_string(header.size()) + ")") +
                    (short_row && r.cells.size() < header.size()
                         ? "; missing field for " + name(r.cells.size())
                         : std::string()));
  }
  /// Cell i of r as a finite number (strtod's syntax, nothing after it); DataError otherwise.
  [[nodiscard]] double number(const Row& r, std::size_t i) const {
    if (i >= r.cells.size()) fail(r, i, name(i) + " is missing; a number is required");
    const std::string& s = r.cells[i];
    if (s.empty()) fail(r, i, name(i) + " is empty; a number is required");
    const char* b = s.c_str();
    char* e = nullptr;
    errno = 0;
    const double v = std::strtod(b, &e);
    if (e == b || *e != '\0') fail(r, i, name(i) + ": '" + visible(s) + "' is not a number");
    if (std::isnan(v)) fail(r, i, name(i) + ": '" + visible(s) + "' is NaN; every value must be finite");
    if (!std::isfinite(v) || (errno == ERANGE && std::fabs(v) > 1.0))
      fail(r, i, name(i) + ": '" + visible(s) + "' is infinite; every value must be finite");
    return v;
  }
};

/// Parses CSV text; `where` names it in messages. DataError on a malformed record (an
/// unterminated quote, a character after a closing quote).
inline Table parse(std::string_view text, const std::string& where, const Options& opt = {}) {
  Table t;
  t.where = where;
  std::size_t i = 0, line = 1, line_start = 0;
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") i = line_start = 3;  // UTF-8 BOM
  const char sep = opt.separator;
  bool have_header = !opt.header;
  while (i < text.size()) {
    Row row;
    row.line = line;
    std::string cell;
    bool quoted = false, any = false, comment = false;
    std::size_t cell_col = i - line_start + 1;
    auto end_cell = [&] {
      if (!quoted) {  // trim unquoted cells
        const auto b = cell.find_first_not_of(" \t");
        cell = b == std::string::npos ? std::string() : cell.substr(b, cell.find_last_not_of(" \t") - b + 1);
      }
      row.cells.push_back(std::move(cell));
      row.columns.push_back(cell_col);
      cell.clear();
      quoted = false;
    };
    for (;;) {
      if (i >= text.size()) {
        if (any || !row.cells.empty()) end_cell();
        break;
      }
      const char c = text[i];
      if (c == '"' && cell.find_first_not_of(" \t") == std::string::npos && !quoted) {
        // A quoted field: up to the closing quote, "" is a quote, anything else literal.
        quoted = true;
        any = true;
        cell.clear();
        const std::size_t open_line = line, open_col = i - line_start + 1;
        ++i;
        for (;;) {
          if (i >= text.size())
            throw DataError(t.at(open_line, open_col) + "quoted field never closed");
          if (text[i] == '"') {
            if (i + 1 < text.size() && text[i + 1] == '"') {
              cell += '"';
              i += 2;
              continue;
            }
            ++i;
            break;
          }
          if (text[i] == '\n') {
            ++line;
            line_start = i + 1;
          }
          cell += text[i++];
        }
        // After the closing quote: spaces, then a separator or the end of the record.
        while (i < text.size() && text[i] != sep && (text[i] == ' ' || text[i] == '\t')) ++i;
        if (i < text.size() && text[i] != sep && text[i] != '\n' && text[i] != '\r' &&
            !(opt.comments && text[i] == '#'))
          throw DataError(t.at(line, i - line_start + 1) + "'" + visible(text.substr(i, 1)) +
                          "' after a closing quote; a separator or the end of the line was wanted");
        continue;
      }
      if (c == sep) {
        any = true;
        end_cell();
        ++i;
        cell_col = i - line_start + 1;
        continue;
      }
      if (c == '\r' && (i + 1 == text.size() || text[i + 1] == '\n')) {
        ++i;
        continue;
      }
      if (c == '\n') {
        if (any || !row.cells.empty() || cell.find_first_not_of(" \t\r") != std::string::npos)
          end_cell();
        ++i;
        ++line;
        line_start = i;
        break;
      }
      if (opt.comments && c == '#') {
        comment = true;
        while (i < text.size() && text[i] != '\n') ++i;
        continue;
      }
      if (c == '\r') {  // a lone CR inside a line is no line ending
        throw DataError(t.at(line, i - line_start + 1) +
                        "carriage return (\\x0D) without a line feed; lines end with LF or CRLF");
      }
      cell += c;
      if (c != ' ' && c != '\t') any = true;
      ++i;
    }
    (void)comment;
    const bool blank =
        row.cells.empty() || (row.cells.size() == 1 && row.cells[0].empty() && !quoted);
    if (blank) continue;
    if (!have_header) {
      t.header = row.cells;
      t.header_row = std::move(row);
      have_header = true;
    } else {
      t.rows.push_back(std::move(row));
    }
  }
  if (opt.header && !have_header)
    throw DataError(where + ": empty file (a header row is needed)");
  return t;
}

/// Reads and parses a file: FileError "cannot open <what> '<path>'" when it cannot be read.
inline Table read_file(const std::string& path, const Options& opt = {},
                       const std::string& what = "CSV file") {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError("cannot open " + what + " '" + path + "'");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw FileError("cannot read " + what + " '" + path + "'");
  return parse(s.str(), path, opt);
}

}  // namespace digitus::csv
