// Bounds-checked little-endian reads from a file held in memory, for the vendor binary
// formats (.his, .hnd, .xim). Every read past the end is an InputError naming the file,
// what was being read and where.
#pragma once
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/memory_budget.h"

namespace lt {

// The whole file; InputError when missing or larger than max_bytes (checked before reading).
std::vector<std::uint8_t> read_file_bytes(const std::string& path, std::size_t max_bytes = memory_budget_bytes());
// Up to n bytes from `offset` (fewer when the file ends first; the caller checks the size).
std::vector<std::uint8_t> read_file_range(const std::string& path, std::size_t offset, std::size_t n);

class ByteReader {
public:
    // `base`: where data[0] is in the file (for messages when only a part of it is held).
    ByteReader(const std::vector<std::uint8_t>& data, const std::string& path, std::size_t base = 0)
        : d_(data), path_(path), base_(base) {}

    std::size_t pos() const { return pos_; }
    std::size_t size() const { return d_.size(); }
    std::size_t remaining() const { return d_.size() - pos_; }
    void seek(std::size_t p, const char* what) {
        if (p > d_.size()) truncated(what, p - pos_);
        pos_ = p;
    }
    const std::uint8_t* take(std::size_t n, const char* what) {
        if (n > remaining()) truncated(what, n);
        const std::uint8_t* p = d_.data() + pos_;
        pos_ += n;
        return p;
    }
    std::uint16_t u16(const char* what) {
        const std::uint8_t* p = take(2, what);
        return std::uint16_t(p[0] | (p[1] << 8));
    }
    std::uint32_t u32(const char* what) {
        const std::uint8_t* p = take(4, what);
        return std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[3]) << 24);
    }
    std::int32_t i32(const char* what) { return std::int32_t(u32(what)); }
    std::uint64_t u64(const char* what) {
        const std::uint8_t* p = take(8, what);
        std::uint64_t v = 0;
        for (int k = 7; k >= 0; --k) v = (v << 8) | p[k];
        return v;
    }
    double f64(const char* what) {
        const std::uint64_t bits = u64(what);
        double v;
        std::memcpy(&v, &bits, 8);
        return v;
    }
    // n bytes as text, cut at the first NUL.
    std::string chars(std::size_t n, const char* what) {
        const std::uint8_t* p = take(n, what);
        std::string s(reinterpret_cast<const char*>(p), n);
        const std::size_t nul = s.find('\0');
        return nul == std::string::npos ? s : s.substr(0, nul);
    }
    [[noreturn]] void fail(const std::string& problem) const { throw InputError(path_, problem); }
    const std::string& path() const { return path_; }

private:
    const std::vector<std::uint8_t>& d_;
    const std::string& path_;
    std::size_t base_ = 0;
    std::size_t pos_ = 0;

    [[noreturn]] void truncated(const char* what, std::size_t n) const {
        throw InputError(path_, std::string("truncated: ") + what + " needs " + std::to_string(n) + " bytes at offset " +
                                    std::to_string(base_ + pos_) + ", the file has " + std::to_string(base_ + d_.size()));
    }
};

}  // namespace lt
