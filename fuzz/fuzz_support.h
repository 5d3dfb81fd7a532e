// What every fuzz target shares: the input written to a temporary file (the readers take paths),
// and the rule that a reader may only refuse with InputError.
#pragma once
#include <cstddef>
#include <cstdint>
#include "core/errors.h"
#include <string>

namespace lt::fuzz {

// Writes data to a per-process temporary file named with `suffix` (readers pick formats by
// extension) and returns its path; the file is overwritten on every call.
std::string write_input(const uint8_t* data, size_t size, const std::string& suffix);

}  // namespace lt::fuzz

namespace lt::fuzz {

// What a reader may allocate under the fuzzer (libFuzzer's -rss_limit_mb is 2048 by default).
inline constexpr std::size_t kFuzzMemoryCapBytes = std::size_t(256) << 20;

// A temporary folder for this process holding copies of fuzz/companions/<name>/ (the files a
// folder reader needs beside the fuzzed one); made once, returned on every call.
std::string companion_dir(const std::string& name);

// The input written as `file_name` inside companion_dir(companions): the fuzzed member of a folder.
std::string write_into_companions(const std::string& companions, const std::string& file_name, const uint8_t* data,
                                  size_t size);

}  // namespace lt::fuzz

// The body every target shares: a reader either returns or throws InputError; anything else
// (another exception, a crash, a sanitizer report) is a finding.
#define LT_FUZZ_READER(...)                                                 \
    extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) { \
        try {                                                               \
            __VA_ARGS__;                                                    \
        } catch (const lt::InputError&) {                                   \
        }                                                                   \
        return 0;                                                           \
    }
