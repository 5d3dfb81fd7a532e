// Varian Scan.xml, read as a scan folder beside two small .hnd frames (fuzz/companions).
#include "fuzz_support.h"
#include "io/varian_scan.h"

LT_FUZZ_READER({
    const std::string dir = lt::fuzz::write_into_companions("varian_scan", "Scan.xml", data, size);
    lt::read_varian_scan(dir);
})
