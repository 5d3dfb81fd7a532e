// Elekta XVI _Frames.xml, read as a scan folder beside four small .his frames (fuzz/companions).
#include "fuzz_support.h"
#include "io/elekta_xvi.h"

LT_FUZZ_READER({
    const std::string dir = lt::fuzz::write_into_companions("xvi_frames", "_Frames.xml", data, size);
    lt::read_xvi_scan(dir);
})
