#include "tracking/cpu_backend.h"

#include <stdexcept>

#include "core/errors.h"

namespace lt {

ImageF CpuBackend::render(DrrMode mode, const ViewGeometry& view, const RectI& roi) {
    if (!scene_) throw UsageError("CPU backend: no scene to render DRRs from");
    DrrOptions o = opts_.drr;
    o.roi = roi;
    return render_drr_cpu(scene_->volume(mode), view, o);
}

BackendImage CpuBackend::keep(ImageF img) {
    BackendImage h{next_id_++, img.width, img.height};
    images_.emplace(h.id, std::move(img));
    return h;
}

const ImageF& CpuBackend::get(const BackendImage& img) const {
    const auto it = images_.find(img.id);
    if (it == images_.end()) throw std::invalid_argument("CPU backend: image " + std::to_string(img.id) + " was released");
    return it->second;
}

BackendImage CpuBackend::crop_bilinear(const BackendImage& src, double x0, double y0, int w, int h) {
    return keep(lt::crop_bilinear(get(src), x0, y0, w, h));
}

BackendImage CpuBackend::downsample2(const BackendImage& src) { return keep(lt::downsample2(get(src))); }

BackendImage CpuBackend::histogram_equalize(const BackendImage& src) { return keep(lt::histogram_equalize(get(src))); }

BackendImage CpuBackend::subtract_model(const BackendImage& proj, const BackendImage& drr, const IntensityModel& m) {
    return keep(lt::subtract_model(get(proj), get(drr), m));
}

CentroidSums CpuBackend::centroid_sums(const BackendImage& img) { return lt::centroid_sums(get(img)); }

StructureSums CpuBackend::structure_sums(const BackendImage& img, const RectI& r) {
    return lt::structure_sums(get(img), r);
}

IntensitySums CpuBackend::intensity_sums(const BackendImage& drr, const BackendImage& proj, const RectI& exclude) {
    return lt::intensity_sums(get(drr), get(proj), exclude);
}

AlignmentSums CpuBackend::alignment_sums(const BackendImage& big, const BackendImage& drr, const IntensityModel& m,
                                         const RectI& exclude) {
    return lt::alignment_sums(get(big), get(drr), m, exclude);
}

NccPeak CpuBackend::search(const BackendImage& templ, const BackendImage& target, const RectI& candidates,
                           double exclusion_px, ImageF* map_out) {
    const NccMap map = ncc_map(get(target), get(templ), candidates, opts_.ncc);
    if (map_out) {
        *map_out = ImageF(map.width, map.height);
        for (std::size_t i = 0; i < map.cc.size(); ++i) map_out->px[i] = float(map.cc[i]);
    }
    return find_peak(map, exclusion_px);
}

// The image overload of intensify (tracking/intensify.h) lives here, with the backend it runs on,
// so that GL-only programs linking intensify.cpp pull in no CPU NCC (and no OpenCV).
ImageF intensify(const ImageF& proj, const ImageF& drr, Intensification variant, const RectI& exclude) {
    CpuBackend cpu;
    return cpu.download(intensify(cpu, cpu.upload(proj), cpu.upload(drr), variant, exclude));
}

}  // namespace lt
