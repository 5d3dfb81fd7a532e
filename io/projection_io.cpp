// Projection images through OpenImageIO (and MetaImage), EXR/PNG output.
#include "io/projection_io.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>

#include <OpenImageIO/imageio.h>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/printable.h"
#include "io/ascii.h"
#include "io/exr_header.h"
#include "io/exr_plain.h"
#include "io/metaimage.h"
#include "io/vendor_frames.h"

namespace lt {

namespace fs = std::filesystem;

namespace {

std::string lower_ext(const std::string& path) { return ascii_lower(fs::path(path).extension().string()); }

template <class T>
void to_float(const std::vector<unsigned char>& raw, std::size_t n, std::vector<float>& out) {
    const T* p = reinterpret_cast<const T*>(raw.data());
    for (std::size_t i = 0; i < n; ++i) out[i] = float(p[i]);
}

// OIIO 2.4 converts pixels through buffers sized by the file's layout, not by its pixel count:
// ImageInput::read_scanlines takes whole strips of 64 MB of rows rounded up to a multiple of
// tiff:RowsPerStrip (64 when absent), however few rows the image has, and read_tile one whole
// tile. Fuzz finding: a 2-row EXR a few million pixels wide made it allocate 1 GB.
// OpenEXR decodes in the reading thread, not in its own pool: a projection is 512 scanline
// blocks, and handing each to a pool thread cost a third of the frame loader's time (issue #15;
// the tracker reads frames on a thread of its own already). OIIO's setting is process-wide: made once.
void configure_oiio() {
    static const bool done = OIIO::attribute("exr_threads", -1);  // -1: no OpenEXR threads
    (void)done;
}

void check_oiio_buffers(const std::string& path, const OIIO::ImageSpec& spec, std::size_t memory_cap_bytes) {
    const std::size_t row_bytes = std::max<std::size_t>(1, std::size_t(spec.scanline_bytes(true)));
    const std::size_t strip_rows = std::size_t(std::max(1, spec.get_int_attribute("tiff:RowsPerStrip", 64)));
    std::size_t chunk_rows = std::max<std::size_t>(1, (std::size_t(1) << 26) / row_bytes);
    chunk_rows = (chunk_rows / strip_rows + 1) * strip_rows;  // rounded up, and one strip spare
    if (chunk_rows > memory_cap_bytes / 2 / row_bytes)
        throw InputError(path, "rows of " + std::to_string(row_bytes) + " bytes in strips of " + std::to_string(strip_rows) +
                                   ": the reader's buffer would be over the memory cap");
    if (spec.tile_width > 0 && std::size_t(spec.tile_bytes(true)) > memory_cap_bytes / 2)
        throw InputError(path, "tiles of " + std::to_string(spec.tile_width) + "x" + std::to_string(spec.tile_height) +
                                   " are over the memory cap");
}

ImageF read_oiio(const std::string& path, std::size_t memory_cap_bytes) {
    using OIIO::TypeDesc;
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) throw InputError(path, "cannot open file (missing or not a regular file)");
    if (lower_ext(path) == ".exr") {
        std::vector<std::uint8_t> head;
        const ExrLayout layout = check_exr_header(path, memory_cap_bytes, &head);  // before OpenEXR trusts its sizes
        if (std::optional<ImageF> plain = read_plain_exr(path, layout, std::move(head))) return std::move(*plain);
    }
    // Keep stored values: OIIO would otherwise premultiply colour by alpha (PNG, TIFF).
    (void)OIIO::geterror();  // drop stale global errors so they are not blamed on this file
    configure_oiio();
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    // The reader the extension names, and only that one: given a file name, ImageInput::open and
    // ::create try every other format on a file its own reader refuses (fuzz findings: a ".tif"
    // and a ".png" holding an EXR header got to OpenEXR past the check above, which then allocated
    // 1.6 GB). Given a format name ("tif", "png"), create makes that reader without looking.
    auto in = OIIO::ImageInput::create(lower_ext(path).substr(1), /*do_open=*/false, &config);
    OIIO::ImageSpec opened;
    if (!in || !in->open(path, opened, config)) {
        std::string msg = in ? in->geterror() : std::string();
        if (msg.empty()) msg = OIIO::geterror();
        std::replace(msg.begin(), msg.end(), '\n', ' ');
        if (msg.size() > 300) msg = msg.substr(0, 300) + "...";
        throw InputError(path, "cannot read image: " + msg);
    }
    const OIIO::ImageSpec spec = in->spec();
    if (spec.deep) throw InputError(path, "deep images are not supported");
    if (spec.width <= 0 || spec.height <= 0 || spec.depth > 1)
        throw InputError(path, "not a 2D image (" + std::to_string(spec.width) + "x" + std::to_string(spec.height) + "x" +
                                   std::to_string(spec.depth) + ")");
    const int nch = spec.nchannels;
    if (nch < 1 || nch > 4) throw InputError(path, std::to_string(nch) + " channels: expected 1 to 4");
    const std::size_t w = std::size_t(spec.width), h = std::size_t(spec.height);
    const std::size_t n = w * h * std::size_t(nch);  // each side < 2^31, so n < 2^64
    if (n / std::size_t(nch) / w != h || n > memory_cap_bytes / 8)
        throw InputError(path, "image of " + std::to_string(w) + "x" + std::to_string(h) + " is over the memory cap");
    check_oiio_buffers(path, spec, memory_cap_bytes);

    // Read integers as their native type: OIIO would normalise them to [0, 1] as FLOAT.
    TypeDesc::BASETYPE bt = TypeDesc::BASETYPE(spec.format.basetype);
    TypeDesc read_as = TypeDesc::FLOAT;
    switch (bt) {
        case TypeDesc::UINT8: case TypeDesc::INT8: case TypeDesc::UINT16: case TypeDesc::INT16:
        case TypeDesc::UINT32: case TypeDesc::INT32:
            read_as = TypeDesc(bt);
            break;
        case TypeDesc::HALF: case TypeDesc::FLOAT: case TypeDesc::DOUBLE:
            read_as = TypeDesc::FLOAT;
            break;
        default:
            throw InputError(path, std::string("unsupported pixel type ") + spec.format.c_str());
    }
    // Per-channel formats differ (some EXRs): read everything as FLOAT only if none is integer.
    for (const auto& cf : spec.channelformats)
        if (cf.basetype != spec.format.basetype) read_as = TypeDesc::FLOAT;

    const auto read_pixels = [&](void* into) {
        const bool ok = in->read_image(0, 0, 0, nch, read_as, into);
        // OIIO's TIFF reader reports truncated strips as error text yet returns true (OIIO 2.4),
        // and libpng errors land in OIIO's global error: any error text means bad pixels.
        std::string msg = in->geterror();
        const std::string global = OIIO::geterror();
        if (!global.empty()) msg += (msg.empty() ? "" : " ") + global;
        if (!ok || !msg.empty()) {
            std::replace(msg.begin(), msg.end(), '\n', ' ');
            if (msg.size() > 300) msg = msg.substr(0, 300) + "...";
            throw InputError(path, "cannot read pixels: " + (msg.empty() ? std::string("unknown error") : msg));
        }
        in->close();
    };
    if (read_as == TypeDesc::FLOAT && nch == 1) {  // a projection as we write it: straight into the image
        ImageF img{int(w), int(h)};
        read_pixels(img.px.data());
        return img;
    }
    std::vector<unsigned char> raw(n * read_as.size());
    read_pixels(raw.data());
    std::vector<float> all(n);
    switch (read_as.basetype) {
        case TypeDesc::UINT8: to_float<std::uint8_t>(raw, n, all); break;
        case TypeDesc::INT8: to_float<std::int8_t>(raw, n, all); break;
        case TypeDesc::UINT16: to_float<std::uint16_t>(raw, n, all); break;
        case TypeDesc::INT16: to_float<std::int16_t>(raw, n, all); break;
        case TypeDesc::UINT32: to_float<std::uint32_t>(raw, n, all); break;
        case TypeDesc::INT32: to_float<std::int32_t>(raw, n, all); break;
        default: to_float<float>(raw, n, all); break;
    }
    raw.clear();
    raw.shrink_to_fit();

    ImageF img{int(w), int(h)};
    for (std::size_t p = 0; p < w * h; ++p) {
        const float* px = &all[p * std::size_t(nch)];
        if (nch >= 3) {
            // Grey saved as colour is fine; a real colour image is not a projection.
            auto same = [](float a, float b) { return a == b || (std::isnan(a) && std::isnan(b)); };
            if (!same(px[0], px[1]) || !same(px[0], px[2]))
                throw InputError(path, "colour image: R, G and B differ at pixel (" + std::to_string(p % w) + ", " +
                                           std::to_string(p / w) + "); a projection must be grey");
        }
        img.px[p] = px[0];
    }

    // PFM stores the bottom row first; OIIO's PNM reader already hands rows over top row
    // first (checked by the hand-built PFM test), so no flip here.
    return img;
}

}  // namespace

ImageF read_image_file(const std::string& path, int index_in_file, std::size_t memory_cap_bytes) {
    const std::string ext = lower_ext(path);
    if (ext == ".mha" || ext == ".mhd") {
        MetaReadOptions o;
        o.memory_cap_bytes = memory_cap_bytes;
        o.allow_non_finite = true;  // load_projection reports NaN/Inf with its pixel position
        MetaImage m = read_metaimage_slice(path, index_in_file, o);
        ImageF img;
        img.width = m.grid.size[0];
        img.height = m.grid.size[1];
        img.px = std::move(m.data);
        return img;
    }
    if (index_in_file >= 0)
        throw InputError(path, "index_in_file is only supported for MetaImage (.mha/.mhd) stacks");
    if (ext == ".exr" || ext == ".tif" || ext == ".tiff" || ext == ".pfm" || ext == ".png")
        return read_oiio(path, memory_cap_bytes);
    throw InputError(path, "unsupported projection file type '" + excerpt(ext) + "' (expected .exr, .tif, .tiff, .pfm, .png, .mha, .mhd)");
}

ImageF load_projection(const CbctGeometry& g, std::size_t i) { return load_projection(g, i, nullptr); }

ImageF load_projection(const CbctGeometry& g, std::size_t i, ProjectionLoadInfo* info) {
    if (i >= g.projections.size())
        throw std::out_of_range("load_projection: index " + std::to_string(i) + " of " +
                                std::to_string(g.projections.size()));
    const ProjectionEntry& e = g.projections[i];
    fs::path p(e.file);
    if (p.is_relative() && !g.base_dir.empty()) p = fs::path(g.base_dir) / p;
    const std::string path = p.string();
    std::size_t clamped = 0;
    const bool vendor = e.format != ProjectionFormat::Image;
    ImageF img = vendor ? vendor_frame_line_integrals(g, e, path, clamped) : read_image_file(path, e.index_in_file);
    if (img.width != g.detector.cols || img.height != g.detector.rows)
        throw InputError(path, "is " + std::to_string(img.width) + "x" + std::to_string(img.height) + ", geometry says " +
                                   std::to_string(g.detector.cols) + "x" + std::to_string(g.detector.rows));
    const std::size_t w = std::size_t(img.width);
    if (e.flip_rows)
        for (int r = 0; r < img.height / 2; ++r)
            std::swap_ranges(img.px.begin() + std::ptrdiff_t(std::size_t(r) * w),
                             img.px.begin() + std::ptrdiff_t(std::size_t(r + 1) * w),
                             img.px.begin() + std::ptrdiff_t(std::size_t(img.height - 1 - r) * w));
    for (std::size_t k = 0; k < img.px.size(); ++k)
        if (!std::isfinite(img.px[k]))
            throw InputError(path, std::string(std::isnan(img.px[k]) ? "NaN" : "Inf") + " pixel at (" +
                                       std::to_string(k % w) + ", " + std::to_string(k / w) + ")");
    if (!vendor && g.values == ProjectionValues::Intensity) {
        if (!(g.i0 > 0.0)) throw InputError(path, "intensity projections need a positive i0");
        const double floor_i = g.i0 * kMinIntensityFraction;
        for (float& v : img.px) {
            double intensity = v;
            if (intensity < floor_i) {
                intensity = floor_i;
                ++clamped;
            }
            v = float(-std::log(intensity / g.i0));
        }
        if (double(clamped) > kMaxClampedFraction * double(img.px.size()))
            throw InputError(path, std::to_string(clamped) + " of " + std::to_string(img.px.size()) +
                                       " pixels have intensity <= i0*1e-6 (wrong \"values\" or \"i0\"?)");
    }
    if (info) {
        info->clamped_pixels = clamped;
        info->path = path;
    }
    return img;
}

void write_exr(const std::string& path, const ImageF& img) {
    if (img.empty() || img.px.size() != std::size_t(img.width) * std::size_t(img.height))
        throw std::invalid_argument(path + ": write_exr of an empty or inconsistent image");
    write_atomically(path, [&](const std::string& tmp) {
        auto out = OIIO::ImageOutput::create(tmp);
        if (!out) throw OutputError(path, "cannot create EXR writer: " + OIIO::geterror());
        OIIO::ImageSpec spec(img.width, img.height, 1, OIIO::TypeDesc::FLOAT);
        spec.channelnames = {"Y"};
        // Float DRR mantissas hardly compress: zip saved 4% at 2.6x the write time (512², measured).
        spec.attribute("compression", "none");
        // OIIO stamps the current time (capDate) otherwise: the same image must give the same bytes.
        spec.attribute("DateTime", "");
        if (!out->open(tmp, spec)) throw OutputError(path, "cannot open for writing: " + out->geterror());
        if (!out->write_image(OIIO::TypeDesc::FLOAT, img.px.data()))
            throw OutputError(path, "write failed: " + out->geterror());
        if (!out->close()) throw OutputError(path, "close failed: " + out->geterror());
    });
}

void write_png_preview(const std::string& path, const ImageF& img, float level, float window) {
    if (img.empty() || img.px.size() != std::size_t(img.width) * std::size_t(img.height))
        throw std::invalid_argument(path + ": write_png_preview of an empty or inconsistent image");
    const double win = (window > 0.0f && std::isfinite(window)) ? double(window) : 1e-30;
    const double lo = double(level) - 0.5 * win;
    std::vector<std::uint8_t> px(img.px.size());
    for (std::size_t k = 0; k < px.size(); ++k) {
        const double t = (double(img.px[k]) - lo) / win * 255.0;
        px[k] = std::isnan(t) ? 0 : std::uint8_t(std::clamp(std::nearbyint(t), 0.0, 255.0));
    }
    write_atomically(path, [&](const std::string& tmp) {
        auto out = OIIO::ImageOutput::create(tmp);
        if (!out) throw OutputError(path, "cannot create PNG writer: " + OIIO::geterror());
        OIIO::ImageSpec spec(img.width, img.height, 1, OIIO::TypeDesc::UINT8);
        if (!out->open(tmp, spec)) throw OutputError(path, "cannot open for writing: " + out->geterror());
        if (!out->write_image(OIIO::TypeDesc::UINT8, px.data()))
            throw OutputError(path, "write failed: " + out->geterror());
        if (!out->close()) throw OutputError(path, "close failed: " + out->geterror());
    });
}

void auto_window_level(const ImageF& img, float& level, float& window) {
    std::vector<float> v;
    v.reserve(img.px.size());
    for (float x : img.px)
        if (std::isfinite(x)) v.push_back(x);
    if (v.empty()) {
        level = 0.0f;
        window = 1.0f;
        return;
    }
    auto pick = [&](double q) {
        std::size_t k = std::size_t(std::floor(q * double(v.size() - 1)));
        std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
        return double(v[k]);
    };
    const double lo = pick(0.01), hi = pick(0.99);
    level = float(0.5 * (lo + hi));
    window = hi > lo ? float(hi - lo) : 1.0f;
}

}  // namespace lt
