// 2D images: projections in (EXR, TIFF float32/uint16, PFM, 16-bit PNG, MetaImage 2D or
// a slice of a 3D stack), float images and previews out.
#pragma once
#include <string>

#include "core/errors.h"
#include "core/geometry.h"
#include "core/image.h"

namespace lt {

// Raw pixel values of a 2D image file (integers as their integer values), first channel.
// index_in_file selects a slice of a 3D MetaImage stack (-1 for a 2D file).
ImageF read_image_file(const std::string& path, int index_in_file = -1,
                       std::size_t memory_cap_bytes = kDefaultMemoryCapBytes);

// Projection `i` of a series as line integrals (1/mm·mm): resolves the path against
// g.base_dir, checks its size against the detector, converts intensities with −ln(I/I0),
// refuses NaN/Inf and non-positive intensities. InputError names the file.
ImageF load_projection(const CbctGeometry& g, std::size_t i);

// float32 single-channel OpenEXR, atomic.
void write_exr(const std::string& path, const ImageF& img);
// 8-bit grey PNG preview: value `level` maps to mid-grey, `window` is the full range shown.
void write_png_preview(const std::string& path, const ImageF& img, float level, float window);
// Window/level that shows an image well (1st..99th percentile of finite pixels).
void auto_window_level(const ImageF& img, float& level, float& window);

}  // namespace lt
