// Varian TrueBeam .xim frames: the header and properties alone, then the whole frame.
#include "fuzz_support.h"
#include "io/varian_xim.h"

LT_FUZZ_READER({
    const std::string path = lt::fuzz::write_input(data, size, ".xim");
    try { lt::read_xim(path, true, lt::fuzz::kFuzzMemoryCapBytes); } catch (const lt::InputError&) {}
    lt::read_xim(path, false, lt::fuzz::kFuzzMemoryCapBytes);
})
