// SHA-256 against the FIPS 180-4 / NIST example digests, and the folder digest's sensitivity.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/errors.h"
#include "core/sha256.h"
#include "support/test_support.h"

namespace lt {

TEST(Sha256, NistVectors) {
    EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
              "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
    // One million 'a', fed in odd-sized pieces (crosses block boundaries at every offset).
    Sha256 h;
    const std::string piece(997, 'a');
    std::size_t left = 1000000;
    while (left) {
        const std::size_t k = std::min(left, piece.size());
        h.update(piece.data(), k);
        left -= k;
    }
    EXPECT_EQ(h.hex(), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
    // 55 and 56 bytes: the padding needs one more block at 56.
    EXPECT_EQ(sha256_hex(std::string(55, 'a')), "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318");
    EXPECT_EQ(sha256_hex(std::string(56, 'a')), "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a");
}

TEST(Sha256, FilesAndFolders) {
    namespace fs = std::filesystem;
    const std::string dir = test::scratch_dir("sha256");
    fs::create_directories(dir + "/series/sub");
    std::ofstream(dir + "/series/a.dcm") << "abc";
    std::ofstream(dir + "/series/sub/b.dcm") << "def";
    EXPECT_EQ(sha256_of_path(dir + "/series/a.dcm"), sha256_hex("abc"));
    const std::string folder = sha256_of_path(dir + "/series");
    EXPECT_EQ(folder.size(), 64u);
    std::ofstream(dir + "/series/sub/b.dcm") << "deg";  // one byte changed
    EXPECT_NE(sha256_of_path(dir + "/series"), folder);
    EXPECT_THROW(sha256_of_path(dir + "/absent.mha"), InputError);
}

}  // namespace lt
