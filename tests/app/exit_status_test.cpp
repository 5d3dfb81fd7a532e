// The exit statuses (app/exit_status.h): each typed error maps to its own status with one line
// naming the command; the table README.md shows is the one `lungtrack --help` prints; out of
// memory in a real run (an address-space limit) is status 5, not a crash or "internal error".
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <fstream>
#include <new>
#include <sstream>

#include "app/exit_status.h"
#include "core/errors.h"
#include "support/test_support.h"

namespace lt {
namespace {

// What report_current_exception writes and returns for `thrower`'s exception.
std::pair<int, std::string> report(const std::function<void()>& thrower) {
    std::FILE* f = std::tmpfile();
    int status = -1;
    try {
        thrower();
    } catch (...) {
        status = int(report_current_exception("drr", f));
    }
    std::rewind(f);
    std::string text;
    for (int c; (c = std::fgetc(f)) != EOF;) text += char(c);
    std::fclose(f);
    return {status, text};
}

TEST(ExitStatus, EachTypedErrorHasItsOwnStatusAndOneLine) {
    struct Case {
        int status;
        std::function<void()> thrower;
        std::string words;
    };
    const Case cases[] = {
        {2, [] { throw InputError("ct.mha", "truncated"); }, "lungtrack drr: error: ct.mha: truncated"},
        {2, [] { throw UsageError("option --out: empty\nfolder name"); }, "option --out: empty\\x0afolder name"},
        {3, [] { throw OutputError("out/drr_0000.exr", "No space left on device"); },
         "lungtrack drr: error: cannot write out/drr_0000.exr: No space left on device"},
        {4, [] { throw GlError("no GL context\n(LT_GL_DISABLE=1)"); }, "lungtrack drr: GL error: no GL context"},
        {5, [] { throw std::bad_alloc(); }, "lungtrack drr: error: out of memory"},
        {1, [] { throw std::logic_error("a broken invariant"); }, "internal error: a broken invariant"},
        {1, [] { throw 42; }, "internal error"},
    };
    for (const Case& c : cases) {
        const auto [status, text] = report(c.thrower);
        EXPECT_EQ(status, c.status) << text;
        EXPECT_NE(text.find(c.words), std::string::npos) << text;
        EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << "one line: " << text;
    }
    // Distinct statuses: no two kinds of failure share one.
    std::vector<int> seen;
    for (const ExitStatusRow& r : exit_status_rows()) seen.push_back(int(r.status));
    std::sort(seen.begin(), seen.end());
    EXPECT_EQ(std::adjacent_find(seen.begin(), seen.end()), seen.end());
    EXPECT_EQ(seen, (std::vector<int>{0, 1, 2, 3, 4, 5}));
}

TEST(ExitStatus, ReadmeAndHelpShowTheTable) {
    std::ifstream in(std::string(LT_SOURCE_DIR) + "/README.md");
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string readme = ss.str();
    for (const ExitStatusRow& r : exit_status_rows()) {
        const std::string row = "| " + std::to_string(int(r.status)) + " | " + r.meaning + " |";
        EXPECT_NE(readme.find(row), std::string::npos) << "README.md lacks the row " << row;
    }
    const auto help = test::run_lungtrack("--help");
    EXPECT_EQ(help.exit_status, 0);
    EXPECT_NE(help.output.find("exit status:\n" + exit_status_table()), std::string::npos) << help.output;
}

TEST(ExitStatus, OutOfMemoryIsStatus5) {
    // A 2 GiB address space and a CT of 1024^3 shorts (2 GiB, under the 64 GiB memory budget
    // given): the reader's allocation fails as on a machine without the memory.
    const std::string dir = test::scratch_dir("exit_status_oom");
    {
        std::ofstream h(dir + "/big.mhd");
        h << "ObjectType = Image\nNDims = 3\nDimSize = 1024 1024 1024\nElementSpacing = 1 1 1\n"
             "ElementType = MET_SHORT\nElementDataFile = big.raw\n";
    }
    {
        std::ofstream raw(dir + "/big.raw", std::ios::binary);
    }
    std::filesystem::resize_file(dir + "/big.raw", std::uintmax_t(1) << 31);  // sparse: no disk used
    const auto r = test::run_shell("ulimit -v 2097152; " + std::string(LT_BINARY) + " convert --memory-budget-gb 64 --ct " +
                                   dir + "/big.mhd --out " + dir + "/out 2>&1");
    EXPECT_EQ(r.exit_status, 5) << r.output;
    EXPECT_NE(r.output.find("out of memory"), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
}

}  // namespace
}  // namespace lt
