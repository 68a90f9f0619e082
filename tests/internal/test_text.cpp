// The shared text-parsing rules (csqmi/internal/text.hpp) on hand-worked inputs.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "csqmi/internal/text.hpp"

using namespace csqmi::internal;

TEST_CASE("lines end at LF, a CR before it is dropped, a last line without LF counts") {
  const std::string text = "a b\r\n\nc\rd\n  last";
  LineCursor lines(text);
  std::string_view line;
  REQUIRE(lines.next(&line));
  CHECK(line == "a b");
  CHECK(lines.lineNumber() == 1);
  CHECK(lines.position() == 5);
  CHECK(lines.lineEnded());
  REQUIRE(lines.next(&line));
  CHECK(line.empty());
  CHECK(lines.lineNumber() == 2);
  REQUIRE(lines.next(&line));
  CHECK(line == "c\rd");  // only a CR right before the line end goes
  REQUIRE(lines.next(&line));
  CHECK(line == "  last");
  CHECK(lines.lineNumber() == 4);
  CHECK_FALSE(lines.lineEnded());
  CHECK(lines.position() == text.size());
  CHECK_FALSE(lines.next(&line));

  // A final CR without LF is a line end too; starting mid-text keeps the line count.
  LineCursor tail("x\r", 0, 0);
  REQUIRE(tail.next(&line));
  CHECK(line == "x");
  LineCursor mid(text, 5, 1);
  REQUIRE(mid.next(&line));
  CHECK(line.empty());
  CHECK(mid.lineNumber() == 2);
  LineCursor empty("");
  CHECK_FALSE(empty.next(&line));
  CHECK(empty.lineNumber() == 0);
}

TEST_CASE("tokens are separated by runs of blanks other than LF") {
  std::vector<std::string_view> tok{"stale"};
  splitTokens(" \tv\v1.5\f-2 \r 3\r", &tok);
  CHECK(tok == std::vector<std::string_view>{"v", "1.5", "-2", "3"});
  splitTokens("", &tok);
  CHECK(tok.empty());
  splitTokens(" \t\r\v\f", &tok);
  CHECK(tok.empty());
  // NUL and other control bytes are not blanks: they stay in the token (the readers reject them).
  splitTokens(std::string_view("a\0b c", 5), &tok);
  REQUIRE(tok.size() == 2);
  CHECK(tok[0] == std::string_view("a\0b", 3));
  CHECK(joinTokens(tok, 0) == std::string("a\0b c", 5));
  splitTokens("k v1 v2", &tok);
  CHECK(joinTokens(tok, 1) == "v1 v2");
  CHECK(joinTokens(tok, 3).empty());
}

TEST_CASE("numbers are whole tokens in the C locale with one optional '+'") {
  double d = 0;
  CHECK(parseNumber("1.5", &d));
  CHECK(d == 1.5);
  CHECK(parseNumber("+7", &d));
  CHECK(d == 7.0);
  CHECK(parseNumber("-2e-3", &d));
  CHECK(d == -0.002);
  CHECK(parseNumber("nan", &d));
  CHECK(std::isnan(d));
  CHECK(parseNumber("-inf", &d));
  CHECK(d == -std::numeric_limits<double>::infinity());
  for (const char* bad : {"", "+", "+-1", "++1", "1,5", "1.5x", " 1", "0x10", "--1", "e5"}) {
    INFO(bad);
    bool oor = true;
    CHECK_FALSE(parseNumber(bad, &d, &oor));
    CHECK_FALSE(oor);
  }
  bool oor = false;
  CHECK_FALSE(parseNumber("1e999", &d, &oor));
  CHECK(oor);
  float f = 0;
  CHECK_FALSE(parseNumber("1e60", &f, &oor));
  CHECK(oor);
  CHECK(parseNumber("0.1", &f));
  CHECK(f == 0.1f);  // rounded once to float, not via double

  uint8_t u8 = 0;
  CHECK(parseNumber("255", &u8));
  CHECK(u8 == 255);
  CHECK_FALSE(parseNumber("256", &u8, &oor));
  CHECK(oor);
  CHECK_FALSE(parseNumber("-1", &u8, &oor));
  CHECK_FALSE(oor);  // not a number of an unsigned type at all
  int64_t i = 0;
  CHECK(parseNumber("+42", &i));
  CHECK(i == 42);
  CHECK(parseNumber("-9223372036854775808", &i));
  CHECK(i == std::numeric_limits<int64_t>::min());
  CHECK_FALSE(parseNumber("1.0", &i));
  CHECK_FALSE(parseNumber("1e3", &i));
}

TEST_CASE("input text in messages: quoted, at most 40 characters, other bytes as hex escapes") {
  CHECK(quoted("abc") == "'abc'");
  CHECK(quoted("") == "''");
  CHECK(quoted(std::string_view("a\0\x7f\n", 4)) == "'a\\x00\\x7f\\x0a'");
  CHECK(quoted("\xc3\xa9") == "'\\xc3\\xa9'");  // UTF-8 e-acute: two bytes
  const std::string forty(40, 'x');
  CHECK(quoted(forty) == "'" + forty + "'");
  CHECK(quoted(forty + "yz") == "'" + forty + "...'");
}

TEST_CASE("lower case in the C locale") {
  CHECK(toLowerAscii("Mesh.PLY") == "mesh.ply");
  CHECK(toLowerAscii("\xc3\x89-Z_9") == "\xc3\x89-z_9");  // bytes beyond ASCII unchanged
}
