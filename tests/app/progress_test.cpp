// app/progress.h: what a terminal and a log see of long work.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "app/progress.h"

namespace lt {

TEST(Progress, TextCarriesCountRateAndTimeLeft) {
    EXPECT_EQ(format_duration(38.2), "0:38");
    EXPECT_EQ(format_duration(725), "12:05");
    EXPECT_EQ(format_duration(3723), "1:02:03");
    EXPECT_EQ(format_duration(NAN), "?");
    // 120 of 660 in 10 s: 12/s, 540 left -> 45 s.
    EXPECT_EQ(progress_text("track", 120, 660, 10.0, "weak 3", false), "track: 120/660 (18%)  12.0/s  0:45 left  weak 3");
    const std::string bar = progress_text("track", 330, 660, 10.0, "", true);
    EXPECT_EQ(bar, "track [############            ] 330/660  33.0/s  0:10 left");
    EXPECT_EQ(progress_text("report", 4, 4, 2.0, "", false), "report: 4/4 (100%)  2.0/s  0:02 total");
}

TEST(Progress, LogGetsPlainLinesAndQuietNothing) {
    std::FILE* f = std::tmpfile();
    ASSERT_TRUE(f);
    {
        Progress p("track", 100, false, false, f);
        for (std::size_t i = 1; i <= 100; ++i) p.update(i);
    }
    std::rewind(f);
    std::string text;
    char buf[4096];
    while (std::fgets(buf, sizeof buf, f)) text += buf;
    EXPECT_EQ(text.find('\r'), std::string::npos);
    int lines = 0;
    for (char c : text) lines += c == '\n';
    EXPECT_EQ(lines, 10) << text;  // one per tenth: 10%, ..., 90% and the final line
    EXPECT_NE(text.find("track: 100/100 (100%)"), std::string::npos) << text;
    std::fclose(f);

    std::FILE* q = std::tmpfile();
    {
        Progress p("track", 100, true, true, q);
        for (std::size_t i = 1; i <= 100; ++i) p.update(i);
    }
    EXPECT_EQ(std::ftell(q), 0L);
    std::fclose(q);
}

}  // namespace lt
