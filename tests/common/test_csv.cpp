// The one CSV reader (digitus/common/csv.hpp): RFC 4180 quoting, CRLF, a UTF-8 BOM, comments,
// blank lines, and errors naming file, line and column. Expectations written out by hand.
#include <catch2/catch.hpp>

#include <fstream>

#include "digitus/common/csv.hpp"

using digitus::DataError;
namespace csv = digitus::csv;
using Catch::Matchers::Contains;

TEST_CASE("csv - header, rows, lines and columns of plain text") {
  const csv::Table t = csv::parse("t,u,y\n0,1,2\n0.01, 3 ,4\n", "f.csv");
  REQUIRE(t.header == std::vector<std::string>{"t", "u", "y"});
  REQUIRE(t.rows.size() == 2);
  CHECK(t.rows[0].cells == std::vector<std::string>{"0", "1", "2"});
  CHECK(t.rows[1].cells == std::vector<std::string>{"0.01", "3", "4"});  // trimmed
  CHECK(t.rows[1].line == 3);
  CHECK(t.rows[1].columns == std::vector<std::size_t>{1, 6, 10});
  CHECK(t.column("u") == 1);
  CHECK(t.number(t.rows[1], 0) == 0.01);
}

TEST_CASE("csv - RFC 4180 quoting: separators, line breaks and doubled quotes inside") {
  const csv::Table t =
      csv::parse("name,note\n\"a, b\",\"say \"\"hi\"\"\"\n\"two\nlines\",x\nlast,\"\"\n", "q.csv");
  REQUIRE(t.rows.size() == 3);
  CHECK(t.rows[0].cells == std::vector<std::string>{"a, b", "say \"hi\""});
  CHECK(t.rows[1].cells == std::vector<std::string>{"two\nlines", "x"});
  CHECK(t.rows[1].line == 3);
  CHECK(t.rows[2].line == 5);  // after the quoted line break
  CHECK(t.rows[2].cells == std::vector<std::string>{"last", ""});
}

TEST_CASE("csv - CRLF, a UTF-8 BOM, blank lines, comments, no final newline") {
  csv::Options o;
  o.comments = true;
  const csv::Table t =
      csv::parse("\xEF\xBB\xBFtime_s,index\r\n\r\n# a comment\r\n0,10 # trailing\r\n1,20", "s.csv", o);
  REQUIRE(t.header == std::vector<std::string>{"time_s", "index"});  // no BOM in the name
  REQUIRE(t.rows.size() == 2);
  CHECK(t.rows[0].cells == std::vector<std::string>{"0", "10"});
  CHECK(t.rows[0].line == 4);
  CHECK(t.rows[1].cells == std::vector<std::string>{"1", "20"});
  CHECK(t.header_row.columns[0] == 1);  // columns count from after the BOM
}

TEST_CASE("csv - another separator (the UCI EMG files are tab-separated)") {
  csv::Options o;
  o.separator = '\t';
  const csv::Table t = csv::parse("time\tch1\tclass\n1\t-0.5\t3\n\"q\"\t\"r\"\t4\n", "u.txt", o);
  CHECK(t.rows[0].cells == std::vector<std::string>{"1", "-0.5", "3"});
  CHECK(t.rows[1].cells == std::vector<std::string>{"q", "r", "4"});  // a tab after a quote
}

TEST_CASE("csv - errors name file, line and column, with invisible characters shown") {
  CHECK_THROWS_WITH(csv::parse("a,b\n\"open,1\n", "e.csv"),
                    Contains("e.csv:2:1:") && Contains("never closed"));
  CHECK_THROWS_WITH(csv::parse("a,b\n\"x\"y,1\n", "e.csv"),
                    Contains("e.csv:2:4:") && Contains("after a closing quote"));
  CHECK_THROWS_WITH(csv::parse("a,b\r1,2\n", "e.csv"), Contains("e.csv:1:4:") && Contains("\\x0D"));
  CHECK_THROWS_WITH(csv::parse("", "e.csv"), Contains("e.csv") && Contains("empty"));
  const csv::Table t = csv::parse("a,b\n1,\xC2\xA0\n2,nan\n3,1e999\n4\n", "n.csv");
  CHECK_THROWS_WITH(t.number(t.rows[0], 1),
                    Contains("n.csv:2:3:") && Contains("'\\xC2\\xA0' is not a number") &&
                        Contains("column 'b'"));
  CHECK_THROWS_WITH(t.number(t.rows[1], 1), Contains("n.csv:3:3:") && Contains("is NaN"));
  CHECK_THROWS_WITH(t.number(t.rows[2], 1), Contains("n.csv:4:3:") && Contains("is infinite"));
  CHECK_THROWS_WITH(t.require_cells(t.rows[3], 2),
                    Contains("n.csv:5:") && Contains("1 fields") &&
                        Contains("missing field for column 'b'"));
  CHECK_THROWS_WITH(t.column("y", "output"),
                    Contains("n.csv:1:") && Contains("no column 'y' (output)") &&
                        Contains("columns found: a,b"));
}

TEST_CASE("csv - read_file reads bytes as they are - a missing file is a FileError") {
  const std::string path = std::string(DIGITUS_BINARY_DIR) + "/test_csv_bom.csv";
  {
    std::ofstream f(path, std::ios::binary);
    f << "\xEF\xBB\xBFt,u\r\n0,1\r\n";
  }
  const csv::Table t = csv::read_file(path);
  CHECK(t.header == std::vector<std::string>{"t", "u"});
  CHECK(t.where == path);
  CHECK_THROWS_AS(csv::read_file(path + ".missing"), digitus::FileError);
}
