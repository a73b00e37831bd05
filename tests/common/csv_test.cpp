#include "common/csv.h"

#include <gtest/gtest.h>

#include <sstream>

#include "common/input_error.h"
#include "tests/test_util/input_error_assertions.h"

namespace kart {
namespace {

CsvTable parse(const std::string& text) {
  std::istringstream in(text);
  return readCsv(in, "inline.csv");
}

// Expects parse(text) to throw an InputError at `line` naming `field`, with `words` in it.
void expectError(const std::string& text, int line, const std::string& field,
                 const std::string& words) {
  test::expectInputError([&] { parse(text); }, {"inline.csv", line, field, words});
}

TEST(Csv, ReadsCommentHeaderAndRows) {
  const CsvTable table = parse("# a_m, b\n1, 2.5\n\n# note\n-3e2,+4\n");
  ASSERT_EQ(table.columns, (std::vector<std::string>{"a_m", "b"}));
  ASSERT_EQ(table.rows.size(), 2u);
  EXPECT_EQ(table.rows[1][0], -300.0);
  EXPECT_EQ(table.rows[1][1], 4.0);
  EXPECT_EQ(table.lines, (std::vector<int>{2, 5}));
  EXPECT_EQ(table.column("b"), (std::vector<double>{2.5, 4.0}));
}

TEST(Csv, ReadsPlainHeader) {
  const CsvTable table = parse("t,x\n0,1\n");
  EXPECT_EQ(table.columns, (std::vector<std::string>{"t", "x"}));
}

TEST(Csv, WrongColumnCountNamesLine) { expectError("# a,b\n1,2\n1,2,3\n", 3, "", "expected 2"); }

TEST(Csv, NonNumericNamesLineAndColumn) {
  expectError("# a,b\n1,2\n1,x2\n", 3, "b", "not a number");
}

TEST(Csv, TrailingGarbageIsNotANumber) { expectError("# a,b\n1,2m\n", 2, "b", "not a number"); }

TEST(Csv, EmptyFieldIsNotANumber) { expectError("# a,b\n1,\n", 2, "b", "not a number"); }

TEST(Csv, NonFiniteNamesLineAndColumn) {
  expectError("# a,b\nnan,2\n", 2, "a", "not a finite number");
  expectError("# a,b\n1,inf\n", 2, "b", "not a finite number");
}

TEST(Csv, AColumnGivenTwiceIsRefused) {
  expectError("# a,b,a\n1,2,3\n", 1, "a", "column given twice");
}

TEST(Csv, EmptyFileIsAnError) { expectError("\n\n", 0, "", "empty file"); }

TEST(Csv, MissingColumnIsNamed) {
  const CsvTable table = parse("# a\n1\n");
  EXPECT_THROW(table.columnIndex("b"), InputError);
}

TEST(Csv, ReadsOnlyTheNamedColumnsOfAMixedFile) {
  std::istringstream in("t,source,x\n0,launch,1.5\n0.05,solver,2.5\n");
  const CsvTable table = readCsv(in, "log.csv", {"x", "t"});
  ASSERT_EQ(table.columns, (std::vector<std::string>{"x", "t"}));
  EXPECT_EQ(table.column("x"), (std::vector<double>{1.5, 2.5}));
  EXPECT_EQ(table.column("t"), (std::vector<double>{0.0, 0.05}));
  std::istringstream missing("t,source\n0,launch\n");
  test::expectInputError(
      [&] {
        readCsv(missing, "log.csv", {"t", "x"});
      },
      {"log.csv", 0, "x", "no such column"});
  std::istringstream text("t,x\n0,fast\n");  // a named column must still be numeric
  test::expectInputError([&] { readCsv(text, "log.csv", {"x"}); },
                         {"log.csv", 2, "x", "not a number"});
}

}  // namespace
}  // namespace kart
