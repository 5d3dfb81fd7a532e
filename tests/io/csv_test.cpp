// The one CSV line reader (io/csv.h) every CSV reader uses: commas split, blanks and a CR around
// a cell go, empty cells stay (a trailing comma is an empty last cell).
#include <gtest/gtest.h>

#include "io/csv.h"

namespace lt {
namespace {

using Cells = std::vector<std::string>;

TEST(CsvLine, SplitsAtCommasAndTrimsEachCell) {
    EXPECT_EQ(split_csv_line("a,b,c"), (Cells{"a", "b", "c"}));
    EXPECT_EQ(split_csv_line(" index , u_px\t,v_px\r"), (Cells{"index", "u_px", "v_px"}));
    EXPECT_EQ(split_csv_line("1,,3,"), (Cells{"1", "", "3", ""}));
    EXPECT_EQ(split_csv_line(""), (Cells{""}));
    EXPECT_EQ(split_csv_line(","), (Cells{"", ""}));
    EXPECT_EQ(split_csv_line("note with spaces inside, x"), (Cells{"note with spaces inside", "x"}));
}

}  // namespace
}  // namespace lt
