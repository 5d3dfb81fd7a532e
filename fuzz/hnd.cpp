// Varian OBI .hnd frames: the header alone, then the whole (compressed) frame.
#include "fuzz_support.h"
#include "io/varian_hnd.h"

LT_FUZZ_READER({
    const std::string path = lt::fuzz::write_input(data, size, ".hnd");
    try { lt::read_hnd(path, true, lt::fuzz::kFuzzMemoryCapBytes); } catch (const lt::InputError&) {}
    lt::read_hnd(path, false, lt::fuzz::kFuzzMemoryCapBytes);
})
