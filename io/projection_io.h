// 2D images: projections in (EXR, TIFF float32/uint16, PFM, 16-bit PNG, MetaImage 2D or
// a slice of a 3D stack), float images and previews out.
#pragma once
#include <string>

#include "core/errors.h"
#include "core/geometry.h"
#include "core/image.h"

namespace lt {

// Raw pixel values of a 2D image file (integers as their integer values, never normalised).
// Types by extension: .exr .tif .tiff .pfm .png (OpenImageIO), .mha .mhd (MetaImage).
// index_in_file selects a slice of a 3D MetaImage stack (-1 for a 2D file); it is an
// InputError for other types.
// Row 0 is the top row as the image is seen (also for PFM, which stores the bottom row first;
// note plastimatch writes its .pfm top row first, so its files read upside down here).
// Channels: 1 channel as is; 2 channels (grey + alpha): channel 0; 3 or 4 (RGB[A]): R, G
// and B must be equal (grey saved as colour), else InputError; alpha is ignored.
// Only the first subimage (TIFF page / EXR part) is read. NaN/Inf are returned as stored.
ImageF read_image_file(const std::string& path, int index_in_file = -1,
                       std::size_t memory_cap_bytes = kDefaultMemoryCapBytes);

// Projection `i` of a series as line integrals (1/mm·mm): resolves the path against
// g.base_dir, reads a vendor frame by its entry's format (io/vendor_frames.h) or an image by
// its extension, checks its size against the detector, flips the rows when the entry says so,
// converts intensities with −ln(I/I0), refuses NaN/Inf. InputError names the file.
// Intensities below i0·1e-6 (0 counts from dead/saturated pixels, negative offsets) are
// clamped to i0·1e-6 (line integral ln 1e6 ≈ 13.8), monotonic, and counted in `info`;
// more than 10% of such pixels is an InputError (wrong "values" or "i0"). NaN/Inf: InputError.
struct ProjectionLoadInfo {
    std::size_t clamped_pixels = 0;  // intensity pixels clamped as above
    std::string path;                // the resolved file that was read
};
ImageF load_projection(const CbctGeometry& g, std::size_t i);
ImageF load_projection(const CbctGeometry& g, std::size_t i, ProjectionLoadInfo* info);
inline constexpr double kMinIntensityFraction = 1e-6;
inline constexpr double kMaxClampedFraction = 0.10;

// float32 single-channel ("Y") OpenEXR, uncompressed, no time stamp (same image, same
// bytes), atomic (temporary name ending in .exr, then rename). Output failures throw
// std::runtime_error; an empty image throws std::invalid_argument.
void write_exr(const std::string& path, const ImageF& img);
// 8-bit grey PNG preview, atomic: value `level` maps to mid-grey, `window` is the full
// range shown (level ± window/2 -> 0..255, clamped; NaN -> 0; window <= 0 is treated as tiny).
void write_png_preview(const std::string& path, const ImageF& img, float level, float window);
// Window/level that shows an image well (1st..99th percentile of finite pixels). A flat
// image gets window 1; an image without finite pixels gets level 0, window 1.
void auto_window_level(const ImageF& img, float& level, float& window);

}  // namespace lt
