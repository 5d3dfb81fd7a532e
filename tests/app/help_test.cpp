// One help text: `lungtrack help` prints the README's command list verbatim, per-command help
// and the man page come from it, and --version prints the version.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "app/help.h"
#include "support/test_support.h"

namespace lt {

TEST(Help, ReadmeCommandListIsTheHelpText) {
    std::ifstream in(std::string(LT_SOURCE_DIR) + "/README.md");
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string readme = ss.str(), head = "## The command line\n\n```\n";
    const auto a = readme.find(head);
    ASSERT_NE(a, std::string::npos);
    const auto b = readme.find("```\n", a + head.size());
    ASSERT_NE(b, std::string::npos);
    EXPECT_EQ(readme.substr(a + head.size(), b - a - head.size()), command_list());
}

TEST(Help, CommandsVersionAndManPage) {
    auto r = test::run_lungtrack("help");
    EXPECT_EQ(r.exit_status, 0);
    EXPECT_NE(r.output.find(command_list()), std::string::npos) << r.output;
    r = test::run_lungtrack("help track");
    EXPECT_EQ(r.exit_status, 0);
    EXPECT_EQ(r.output.rfind("lungtrack track  --ct CT", 0), 0u) << r.output;
    EXPECT_NE(r.output.find("summary.json"), std::string::npos) << r.output;
    r = test::run_lungtrack("help nonsense");
    EXPECT_EQ(r.exit_status, 2);
    EXPECT_NE(r.output.find("unknown command 'nonsense'"), std::string::npos) << r.output;
    r = test::run_lungtrack("--version");
    EXPECT_EQ(r.exit_status, 0);
    EXPECT_EQ(r.output, std::string("lungtrack ") + LT_VERSION + "\n");
    const std::string man = man_page();
    EXPECT_EQ(man.rfind(".TH LUNGTRACK 1", 0), 0u);
    EXPECT_NE(man.find(".B report"), std::string::npos);
    EXPECT_NE(man.find("\\-\\-results"), std::string::npos);  // dashes escaped for troff
}

}  // namespace lt
