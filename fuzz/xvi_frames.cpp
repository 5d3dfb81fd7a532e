// Elekta XVI _Frames.xml, read as a scan folder beside four small .his frames (fuzz/companions).
#include <filesystem>

#include "fuzz_support.h"
#include "io/elekta_xvi.h"

LT_FUZZ_READER({
    const std::string dir = lt::fuzz::companion_dir("xvi_frames");
    const std::string xml = lt::fuzz::write_input(data, size, ".xml");
    std::filesystem::copy_file(xml, std::filesystem::path(dir) / "_Frames.xml",
                               std::filesystem::copy_options::overwrite_existing);
    lt::read_xvi_scan(dir);
})
