// MetaImage (.mha, .mhd + raw): the CT (HU), labels, and projection stacks.
#pragma once
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/volume.h"

namespace lt {

enum class MetaElementType { UChar, Char, UShort, Short, UInt, Int, Float, Double };

struct MetaReadOptions {
    std::size_t memory_cap_bytes = kDefaultMemoryCapBytes;  // refuse headers needing more
    bool allow_non_finite = false;                          // NaN/Inf voxels are an error by default
};

// A MetaImage of 2 or 3 dimensions, values converted to float (integers keep their
// integer values: never normalised). A 2D image has size[2] == 1.
struct MetaImage {
    int ndims = 3;
    MetaElementType element_type = MetaElementType::Float;
    GridGeometry grid;
    std::vector<float> data;  // i fastest
};

// Throws InputError naming the file for every problem (truncated, DimSize/data mismatch,
// unknown element type or key, memory cap, NaN/Inf...).
MetaImage read_metaimage(const std::string& path, const MetaReadOptions& opts = {});

// Reads only slice `index` (k) of a 3D stack, or the 2D image when index < 0.
MetaImage read_metaimage_slice(const std::string& path, int index, const MetaReadOptions& opts = {});

// The planning CT in HU (3D).
VolumeF read_ct_hu(const std::string& path, const MetaReadOptions& opts = {});
// A tumour label: uint8, must lie on `ct_grid` (InputError otherwise).
VolumeU8 read_label(const std::string& path, const GridGeometry& ct_grid, const MetaReadOptions& opts = {});

// Writers (atomic: temporary name, then rename). .mha writes one file, .mhd writes .mhd + .raw.
void write_metaimage(const std::string& path, const VolumeF& vol, MetaElementType stored_as, bool compress);
void write_metaimage(const std::string& path, const VolumeU8& vol, bool compress);

}  // namespace lt
