// annotations.json: strict reading (a corrupt file is refused, never silently replaced),
// atomic saving, toggle/note semantics.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/annotations.h"
#include "core/errors.h"
#include "support/test_support.h"

namespace lt {
namespace {

std::string slurp(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

TEST(Annotations, MissingFileIsAnEmptySet) {
    const std::string dir = test::scratch_dir("ann_missing");
    const Annotations a = Annotations::load(dir + "/annotations.json", 10);
    EXPECT_EQ(a.count(), 0u);
}

TEST(Annotations, ReadsTheDocumentedMinimalForm) {
    const Annotations a = Annotations::parse(R"({"misses": [{"index": 5, "note": ""}, {"index": 7}]})", "a.json", 10);
    EXPECT_EQ(a.count(), 2u);
    EXPECT_TRUE(a.is_miss(5));
    EXPECT_TRUE(a.is_miss(7));
    EXPECT_FALSE(a.is_miss(6));
    EXPECT_EQ(a.note(7), "");
}

TEST(Annotations, ToggleAndNotes) {
    Annotations a;
    EXPECT_TRUE(a.toggle_miss(3));
    EXPECT_TRUE(a.is_miss(3));
    a.set_note(3, "rib crossing");
    EXPECT_EQ(a.note(3), "rib crossing");
    EXPECT_FALSE(a.toggle_miss(3));
    EXPECT_FALSE(a.is_miss(3));
    EXPECT_EQ(a.note(3), "");  // unmarking drops the note
    a.set_note(4, "blurred");  // a note marks a miss
    EXPECT_TRUE(a.is_miss(4));
}

TEST(Annotations, SaveIsAtomicAndRoundTrips) {
    const std::string dir = test::scratch_dir("ann_save");
    const std::string path = dir + "/annotations.json";
    Annotations a;
    a.set_miss(9, "quote \" and \\ backslash");
    a.set_miss(2);
    a.save(path);
    // Nothing but the target is left in the folder (the temporary was renamed).
    int files = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
        ++files;
        EXPECT_EQ(e.path().filename(), "annotations.json");
    }
    EXPECT_EQ(files, 1);
    // An independent reading of the JSON: sorted by index, fields as documented.
    const auto j = nlohmann::json::parse(slurp(path));
    ASSERT_EQ(j["misses"].size(), 2u);
    EXPECT_EQ(j["misses"][0]["index"], 2);
    EXPECT_EQ(j["misses"][0]["note"], "");
    EXPECT_EQ(j["misses"][1]["index"], 9);
    EXPECT_EQ(j["misses"][1]["note"], "quote \" and \\ backslash");
    const Annotations b = Annotations::load(path, 10);
    EXPECT_EQ(b.misses(), a.misses());
}

TEST(Annotations, CorruptFilesAreRefusedNamingTheFile) {
    const char* bad[] = {
        "{\"misses\": [{\"index\": 5",                    // truncated
        "[]",                                              // not an object
        "{\"misses\": {}}",                                // not an array
        "{\"misses\": [{\"index\": 10}]}",                 // outside 0..9
        "{\"misses\": [{\"index\": -1}]}",
        "{\"misses\": [{\"index\": 1.5}]}",
        "{\"misses\": [{\"index\": 1}, {\"index\": 1}]}",  // duplicate
        "{\"misses\": [{\"index\": 1, \"note\": 3}]}",
        "{\"misses\": [{\"index\": 1, \"colour\": 3}]}",   // unknown key
        "{\"misses\": [], \"extra\": 1}",
        "{\"version\": 2, \"misses\": []}",
        "",
    };
    const std::string dir = test::scratch_dir("ann_corrupt");
    const std::string path = dir + "/annotations.json";
    for (const char* text : bad) {
        {
            std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
        }
        try {
            (void)Annotations::load(path, 10);
            ADD_FAILURE() << "accepted: " << text;
        } catch (const InputError& e) {
            EXPECT_EQ(e.file(), path);
            EXPECT_NE(std::string(e.what()).find("left untouched"), std::string::npos) << e.what();
        }
        EXPECT_EQ(slurp(path), text);  // reading never changes the file
    }
}

}  // namespace
}  // namespace lt
