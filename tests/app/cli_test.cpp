// The command line's contract: bad usage is a one-line error with exit status 2.
#include <gtest/gtest.h>

#include "support/test_support.h"

namespace lt {
namespace {

TEST(Cli, NoCommandIsUsageErrorWithStatus2) {
    const auto r = test::run_lungtrack("");
    EXPECT_EQ(r.exit_status, 2);
    EXPECT_NE(r.output.find("usage:"), std::string::npos) << r.output;
}

TEST(Cli, UnknownCommandIsStatus2) {
    const auto r = test::run_lungtrack("frobnicate");
    EXPECT_EQ(r.exit_status, 2);
    EXPECT_NE(r.output.find("unknown command"), std::string::npos) << r.output;
}

TEST(Cli, HelpIsStatus0) {
    const auto r = test::run_lungtrack("--help");
    EXPECT_EQ(r.exit_status, 0);
    EXPECT_NE(r.output.find("track"), std::string::npos);
}

}  // namespace
}  // namespace lt
