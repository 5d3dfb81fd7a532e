#include "io/vendor_frames.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "io/ascii.h"
#include "core/errors.h"
#include "io/elekta_xvi.h"
#include "io/projection_io.h"
#include "io/varian_hnd.h"
#include "io/varian_xim.h"

namespace lt {

namespace fs = std::filesystem;

namespace {

struct Counts {
    int cols = 0, rows = 0;
    std::vector<std::uint32_t> px;
};

Counts read_varian_counts(ProjectionFormat f, const std::string& path) {
    Counts c;
    if (f == ProjectionFormat::VarianHnd) {
        HndFrame h = read_hnd(path);
        c.cols = h.cols;
        c.rows = h.rows;
        c.px = std::move(h.pixels);
    } else {
        XimFrame x = read_xim(path);
        if (x.pixels.empty()) throw InputError(path, "holds no image (0x0 frame)");
        c.cols = x.cols;
        c.rows = x.rows;
        c.px = std::move(x.pixels);
    }
    return c;
}

}  // namespace

std::vector<std::string> list_files_with_extension(const std::string& dir, const std::string& ext, bool recursive,
                                                   const std::string& skip_dir) {
    std::vector<std::string> out;
    std::error_code ec;
    const std::string skip = ascii_lower(skip_dir);
    if (recursive) {
        fs::recursive_directory_iterator it(dir, ec), end;
        for (; !ec && it != end; it.increment(ec)) {
            if (it->is_directory(ec) && !skip.empty() && ascii_lower(it->path().filename().string()) == skip) {
                it.disable_recursion_pending();
                continue;
            }
            if (it->is_regular_file(ec) && ascii_lower(it->path().extension().string()) == ext) out.push_back(it->path().string());
        }
    } else {
        for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
            if (it->is_regular_file(ec) && ascii_lower(it->path().extension().string()) == ext) out.push_back(it->path().string());
    }
    if (ec) throw InputError(dir, "cannot list the folder: " + ec.message());
    std::sort(out.begin(), out.end());
    return out;
}

double xvi_line_integral(unsigned stored) {
    const double x = (stored == 0 || stored >= 65535) ? 65535.0 : 65536.0 - double(stored);
    return std::log(65536.0 / x);
}

ImageF vendor_frame_line_integrals(const CbctGeometry& g, const ProjectionEntry& e, const std::string& path,
                                   std::size_t& clamped) {
    clamped = 0;
    if (e.format == ProjectionFormat::ElektaHis) {
        const HisFile h = read_his(path, std::max(0, e.index_in_file));
        ImageF img{h.cols, h.rows};
        for (std::size_t k = 0; k < h.pixels.size(); ++k) img.px[k] = float(xvi_line_integral(h.pixels[k]));
        return img;
    }
    if (e.format != ProjectionFormat::VarianHnd && e.format != ProjectionFormat::VarianXim)
        throw std::logic_error("vendor_frame_line_integrals: not a vendor frame");
    const Counts c = read_varian_counts(e.format, path);
    Counts air;
    if (!e.air_file.empty()) {
        fs::path ap(e.air_file);
        if (ap.is_relative() && !g.base_dir.empty()) ap = fs::path(g.base_dir) / ap;
        air = read_varian_counts(ascii_lower(ap.extension().string()) == ".hnd" ? ProjectionFormat::VarianHnd
                                                                          : ProjectionFormat::VarianXim,
                                 ap.string());
        if (air.cols != c.cols || air.rows != c.rows)
            throw InputError(ap.string(), "air frame is " + std::to_string(air.cols) + "x" + std::to_string(air.rows) +
                                              ", " + path + " is " + std::to_string(c.cols) + "x" + std::to_string(c.rows));
    } else if (!(e.air_counts > 0.0)) {
        throw InputError(path, "no air frame and no air counts to normalise the frame by");
    }
    if (!(e.air_scale > 0.0) || !std::isfinite(e.air_scale))
        throw InputError(path, "norm chamber ratio " + std::to_string(e.air_scale) + " is not positive");
    ImageF img{c.cols, c.rows};
    for (std::size_t k = 0; k < c.px.size(); ++k) {
        const double i0 = (air.px.empty() ? e.air_counts : double(air.px[k])) * e.air_scale;
        double ratio = i0 > 0.0 ? double(c.px[k]) / i0 : 0.0;
        if (ratio < kMinIntensityFraction) {
            ratio = kMinIntensityFraction;
            ++clamped;
        }
        img.px[k] = float(-std::log(ratio));
    }
    if (double(clamped) > kMaxClampedFraction * double(img.px.size()))
        throw InputError(path, std::to_string(clamped) + " of " + std::to_string(img.px.size()) +
                                   " pixels are darker than 1e-6 of the air frame (wrong air frame or norm chamber?)");
    return img;
}

}  // namespace lt
