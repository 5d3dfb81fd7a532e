// MetaImage (.mha, .mhd + raw): the CT (HU), labels, and projection stacks.
//
// Reader (strict; every problem is an InputError "<file>: <problem>"):
//  - NDims 2 or 3; DimSize (each 1..2^20); ElementSpacing (> 0); Offset, or its synonyms
//    Origin / Position; TransformMatrix, or Rotation / Orientation: NDims² numbers in ITK's
//    order (itk::MetaImageIO): numbers a·N .. a·N+N-1 are the world direction of index axis a,
//    i.e. column a of GridGeometry::direction. Its axes must be orthonormal
//    (to 1e-4; reflections allowed).
//  - ElementType MET_UCHAR/CHAR/USHORT/SHORT/UINT/INT/FLOAT/DOUBLE; BinaryDataByteOrderMSB or
//    ElementByteOrderMSB; CompressedData (zlib) with optional CompressedDataSize;
//    ElementNumberOfChannels must be 1; BinaryData must be True; ObjectType must be Image;
//    HeaderSize (external data only; -1 = data are the last bytes of the file).
//  - ElementDataFile = LOCAL (data follow the header) or one file name relative to the header
//    (file lists and %d patterns are refused). It must be the last key.
//  - Ignored keys (harmless, written by ITK/plastimatch/Slicer): ObjectSubType, Name, ID,
//    ParentID, Comment, FormTypeName, AcquisitionDate, Color, CenterOfRotation,
//    AnatomicalOrientation, ElementSize, ElementMin, ElementMax, Modality, SequenceID,
//    DistanceUnits, ElementSpacingUnits, and ITK's metadata dictionary entries (keys starting
//    "ITK_", e.g. ITK_InputFilterName, and DICOM tags "gggg|eeee"). Any other key is an error. Keys are case-insensitive;
//    a key given twice (or with a synonym) is an error.
//  - The data must have exactly DimSize·sizeof(ElementType) bytes (raw), or inflate to exactly
//    that with nothing after the zlib stream (compressed). The memory cap is checked on the
//    float result before anything is allocated.
// Writer: little-endian, NDims 3, always TransformMatrix/Offset/ElementSpacing; .mhd writes
// its data beside it as <stem>.raw (or <stem>.zraw when compressed). Integer types round to
// nearest (ties to even) and clamp to the type's range; NaN into an integer type throws
// std::invalid_argument. Output failures throw std::runtime_error (nothing half-written).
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

// The header alone (grid, type), data left empty: checks the header, reads no voxel.
MetaImage read_metaimage_header(const std::string& path);

// Reads only slice `index` (k) of a 3D stack, or the 2D image when index < 0 (a 3D file
// with one slice counts as 2D). Raw data: seeks to the slice; compressed: inflates up to
// the slice and keeps only it. The result has ndims 2, size[2] 1 and the slice's origin.
MetaImage read_metaimage_slice(const std::string& path, int index, const MetaReadOptions& opts = {});

// The planning CT in HU (NDims 3 required; any element type).
VolumeF read_ct_hu(const std::string& path, const MetaReadOptions& opts = {});
// A tumour label: values must be integers 0..255 (any element type), and the grid must
// equal `ct_grid` (GridGeometry::same_grid), else InputError "label grid ... differs from CT ...".
VolumeU8 read_label(const std::string& path, const GridGeometry& ct_grid, const MetaReadOptions& opts = {});

// Writers (atomic: temporary name, then rename). .mha writes one file, .mhd writes .mhd + .raw.
void write_metaimage(const std::string& path, const VolumeF& vol, MetaElementType stored_as, bool compress);
void write_metaimage(const std::string& path, const VolumeU8& vol, bool compress);

}  // namespace lt
