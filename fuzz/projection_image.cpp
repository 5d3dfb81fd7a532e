// Projection images through our OpenImageIO wrapper (io/projection_io.h read_image_file). The
// first byte picks the extension (the wrapper chooses the reader by it); the rest is the file.
#include "fuzz_support.h"
#include "io/projection_io.h"

LT_FUZZ_READER({
    static const char* const kExt[] = {".exr", ".tif", ".pfm", ".png", ".mha"};
    if (size < 1) return 0;
    const std::string path = lt::fuzz::write_input(data + 1, size - 1, kExt[data[0] % 5]);
    lt::read_image_file(path, data[0] % 5 == 4 && (data[0] & 0x80) ? 0 : -1, lt::fuzz::kFuzzMemoryCapBytes);
})
