// SHA-256 (FIPS 180-4) of bytes, files and folders: identifies a QA record's inputs.
// Written here (about 100 lines) rather than pulling a crypto library in for one digest.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace lt {

class Sha256 {
public:
    Sha256();
    void update(const void* data, std::size_t bytes);
    void update(std::string_view s) { update(s.data(), s.size()); }
    std::array<std::uint8_t, 32> digest();  // finishes; the object must not be updated after
    std::string hex();                      // digest() as 64 lowercase hex digits

private:
    void block(const std::uint8_t* p);
    std::uint32_t h_[8];
    std::uint8_t buf_[64];
    std::size_t buffered_ = 0;
    std::uint64_t total_bytes_ = 0;
};

std::string sha256_hex(std::string_view bytes);
// A file: the digest of its bytes. A folder (a DICOM series, a vendor scan): the digest of
// "relative/path\0<file digest>\n" over its regular files in sorted order, so renaming,
// adding or changing a file changes it. InputError(path, ...) when it cannot be read.
std::string sha256_of_path(const std::string& path);

}  // namespace lt
