// Messages are safe to print: bytes from a file never reach the terminal as control codes.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/errors.h"
#include "core/printable.h"
#include "io/geometry_json.h"
#include "support/test_support.h"

using namespace lt;

namespace {

bool has_control_byte(const std::string& s) {
    for (unsigned char c : s)
        if ((c < 0x20 && c != '\n') || c == 0x7F) return true;
    return false;
}

}  // namespace

TEST(Printable, EscapesControlBytesAndKeepsText) {
    EXPECT_EQ(printable("plain text 123"), "plain text 123");
    EXPECT_EQ(printable(std::string("a\x1b[31mb", 7)), "a\\x1b[31mb");
    EXPECT_EQ(printable(std::string("\n\t\r\x7f", 4)), "\\x0a\\x09\\x0d\\x7f");
    EXPECT_EQ(printable(std::string("nul\0x", 5)), "nul\\x00x");
    // Valid UTF-8 stays: degrees, times sign, a name with an accent.
    EXPECT_EQ(printable("90\xc2\xb0 512\xc3\x97" "512 Jos\xc3\xa9"), "90\xc2\xb0 512\xc3\x97" "512 Jos\xc3\xa9");
}

TEST(Printable, EscapesInvalidUtf8C1ControlsAndBidiOverrides) {
    EXPECT_EQ(printable("\xff\xfe"), "\\xff\\xfe");
    EXPECT_EQ(printable("\xc2\x9b" "31m"), "\\xc2\\x9b31m");        // C1 CSI
    EXPECT_EQ(printable("\xc0\xaf"), "\\xc0\\xaf");                 // overlong '/'
    EXPECT_EQ(printable("\xe2\x80\xae" "abc"), "\\xe2\\x80\\xaeabc");  // right-to-left override
    EXPECT_EQ(printable("\xe2\x82"), "\\xe2\\x82");                  // truncated sequence
}

TEST(Printable, CutsAtALimitOnACharacterBoundary) {
    EXPECT_EQ(printable("abcdefgh", 4), "abcd...");
    EXPECT_EQ(printable("abc", 4), "abc");
    EXPECT_EQ(printable("ab\xc2\xb0z", 3), "ab...");  // the degree sign would cross the cut
    EXPECT_EQ(excerpt(std::string(500, 'x')).size(), 63u);
}

TEST(Printable, IsIdempotent) {
    const std::string once = printable(std::string("\x1b]0;title\x07 \xff ok", 14));
    EXPECT_EQ(printable(once), once);
}

TEST(Printable, InputErrorEscapesWhatItQuotes) {
    const InputError e("ct\x1b.mha", std::string("header line without '=': '\x1b[2J\x07'"));
    EXPECT_FALSE(has_control_byte(e.what())) << e.what();
    EXPECT_FALSE(has_control_byte(e.problem()));
    EXPECT_EQ(e.file(), "ct\x1b.mha");  // the path itself is kept for opening the file
}

TEST(Printable, CliNeverEchoesAControlByteFromAHeader) {
    const std::string dir = test::scratch_dir("printable_cli");
    const std::string bad = dir + "/evil.mha";
    {
        std::ofstream f(bad, std::ios::binary);
        f << "ObjectType = Image\nNDims = 3\n\x1b[31m\x1b]0;pwned\x07 red text\nElementDataFile = LOCAL\n";
    }
    const std::string geometry = dir + "/g.json";  // valid, so the CT is what fails
    write_geometry_json(geometry, test::stack_geometry(8, 8, 2, "stack.mha"));
    const test::RunResult r = test::run_lungtrack("drr --ct " + bad + " --geometry " + geometry + " --out " + dir + "/out");
    EXPECT_EQ(r.exit_status, 2) << r.output;
    EXPECT_NE(r.output.find("evil.mha"), std::string::npos) << r.output;
    EXPECT_FALSE(has_control_byte(r.output)) << r.output;
}
