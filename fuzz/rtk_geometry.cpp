// RTK geometry XML, with a small MetaImage projection stack (fuzz/companions).
#include <filesystem>

#include "fuzz_support.h"
#include "io/rtk_geometry.h"

LT_FUZZ_READER({
    const std::string dir = lt::fuzz::companion_dir("rtk_geometry");
    const std::string xml = lt::fuzz::write_input(data, size, ".xml");
    lt::read_rtk_geometry(xml, {(std::filesystem::path(dir) / "projections.mha").string()});
})
