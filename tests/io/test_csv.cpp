// CSV: exact number round trips, ragged rows and what the dialect cannot
// carry are errors.
#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

#include "invjac/io/csv.hpp"
#include "../common/errors.hpp"

namespace invjac {
namespace {

using testing::contains;
using testing::errorOf;

TEST(Csv, NumbersRoundTripExactly) {
  for (double v : {0.0, 0.1, -1.5e-7, 1.0 / 3.0, 123456789.123456789, 5e-324, 1.7976931348623157e308}) {
    EXPECT_EQ(parseNumber(formatNumber(v), "v"), v);
  }
  EXPECT_EQ(formatNumber(3.0), "3");
  EXPECT_EQ(formatNumber(0.1), "0.1");
  EXPECT_THROW(parseNumber("1.5x", "v"), std::runtime_error);
  EXPECT_THROW(parseNumber("", "v"), std::runtime_error);
  EXPECT_THROW(parseNumber("nan", "v"), std::runtime_error);
  EXPECT_THROW(parseInteger("3.0", "v"), std::runtime_error);
  EXPECT_THROW(formatNumber(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
}

TEST(Csv, ParsesAndRejectsRaggedRows) {
  const CsvTable t = parseCsv("a,b\r\n1,2\n\n3,4\n");
  ASSERT_EQ(t.header, (std::vector<std::string>{"a", "b"}));
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[1][1], "4");
  EXPECT_EQ(t.column("b"), 1u);
  EXPECT_THROW(t.column("c"), std::runtime_error);
  EXPECT_EQ(formatCsv(t), "a,b\n1,2\n3,4\n");
  EXPECT_TRUE(contains(errorOf([] { parseCsv("a,b\n1,2,3\n", "x.csv"); }), "x.csv: line 2"));
  EXPECT_THROW(parseCsv(""), std::runtime_error);
}

// The CSV dialect has no quoting, so what could not be read back unchanged
// (a stray CR, a comma inside a field) is refused, not passed through
// (fuzz/regressions/csv/stray-cr.csv).
TEST(Csv, WhatCannotRoundTripIsAnError) {
  EXPECT_TRUE(contains(errorOf([] { parseCsv("a,b\n1\r\r,2\n", "x.csv"); }), "x.csv: line 2 holds a control character"));
  EXPECT_THROW(formatCsv(CsvTable{{"a", "b"}, {{"1,5", "2"}}}), std::invalid_argument);
  EXPECT_THROW(formatCsv(CsvTable{{"a"}, {{""}}}), std::invalid_argument);
  const CsvTable tabs = parseCsv("a\tb,c\n");
  EXPECT_EQ(parseCsv(formatCsv(tabs)).header, tabs.header);
}

}  // namespace
}  // namespace invjac
