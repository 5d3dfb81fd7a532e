// An RTSTRUCT: its structure names, then each structure (up to four) rasterised on a small CT
// grid of the seeds' frame of reference.
#include "core/volume.h"
#include "fuzz_support.h"
#include "io/rtstruct.h"

LT_FUZZ_READER({
    const std::string path = lt::fuzz::write_input(data, size, ".dcm");
    lt::GridGeometry grid;
    grid.size = {20, 20, 6};
    grid.spacing_mm = glm::dvec3(1.0, 1.0, 2.0);
    const auto names = lt::rtstruct_structure_names(path);
    for (std::size_t i = 0; i < names.size() && i < 4; ++i) {
        try {
            lt::read_rtstruct_mask(path, names[i], grid, "1.2.826.0.1.3680043.9.7777.2");
        } catch (const lt::InputError&) {
        }
    }
})
