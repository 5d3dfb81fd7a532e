// Elekta XVI .his frames: the header (frame -1) and the first frame's pixels.
#include "fuzz_support.h"
#include "io/elekta_xvi.h"

LT_FUZZ_READER({
    const std::string path = lt::fuzz::write_input(data, size, ".his");
    try { lt::read_his(path, -1, lt::fuzz::kFuzzMemoryCapBytes); } catch (const lt::InputError&) {}
    lt::read_his(path, 0, lt::fuzz::kFuzzMemoryCapBytes);
})
