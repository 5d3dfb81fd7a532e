// Varian Scan.xml, read as a scan folder beside two small .hnd frames (fuzz/companions).
#include <filesystem>

#include "fuzz_support.h"
#include "io/varian_scan.h"

LT_FUZZ_READER({
    const std::string dir = lt::fuzz::companion_dir("varian_scan");
    const std::string xml = lt::fuzz::write_input(data, size, ".xml");
    std::filesystem::copy_file(xml, std::filesystem::path(dir) / "Scan.xml",
                               std::filesystem::copy_options::overwrite_existing);
    lt::read_varian_scan(dir);
})
