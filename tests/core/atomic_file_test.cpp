// Atomic writes: a write that cannot happen is an OutputError naming the target, and leaves
// neither the target changed nor a temporary behind.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "support/test_support.h"

namespace lt {
namespace {

namespace fs = std::filesystem;

std::string read_all(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

TEST(AtomicFile, WritesTheWholeFileAndReplacesTheOld) {
    const std::string dir = test::scratch_dir("atomic_file_ok");
    const std::string path = dir + "/a.txt";
    write_text_atomically(path, "first\n");
    write_text_atomically(path, "second\n");
    EXPECT_EQ(read_all(path), "second\n");
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1);
}

TEST(AtomicFile, AFolderInTheWayIsAnOutputErrorNamingTheFile) {
    const std::string dir = test::scratch_dir("atomic_file_folder");
    const std::string path = dir + "/a.txt";
    fs::create_directories(path);
    try {
        write_text_atomically(path, "x");
        FAIL() << "no error";
    } catch (const OutputError& e) {
        EXPECT_EQ(e.file(), path);
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
    EXPECT_TRUE(fs::is_directory(path));
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1) << "a temporary was left";
}

TEST(AtomicFile, AFolderThatRefusesFilesIsAnOutputError) {
    // A path under a regular file cannot be opened, even by root (chmod would not stop root).
    const std::string dir = test::scratch_dir("atomic_file_under_file");
    write_text_atomically(dir + "/file", "x");
    const std::string path = dir + "/file/a.txt";
    try {
        write_text_atomically(path, "x");
        FAIL() << "no error";
    } catch (const OutputError& e) {
        EXPECT_EQ(e.file(), path);
        EXPECT_NE(e.problem().find("cannot open"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace lt
