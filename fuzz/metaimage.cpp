// MetaImage header and data (LOCAL data, raw or zlib): the whole read, the header alone, a slice.
#include "fuzz_support.h"
#include "io/metaimage.h"

LT_FUZZ_READER({
    const std::string path = lt::fuzz::write_input(data, size, ".mha");
    lt::MetaReadOptions opts;
    opts.memory_cap_bytes = lt::fuzz::kFuzzMemoryCapBytes;
    try { lt::read_metaimage_header(path); } catch (const lt::InputError&) {}
    try { lt::read_metaimage_slice(path, 0, opts); } catch (const lt::InputError&) {}
    lt::read_metaimage(path, opts);
})
