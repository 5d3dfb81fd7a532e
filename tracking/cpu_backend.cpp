#include "tracking/cpu_backend.h"

namespace lt {

ImageF CpuBackend::render_drr(DrrMode mode, const ViewGeometry& view, const RectI& roi) {
    DrrOptions o = opts_.drr;
    o.roi = roi;
    return render_drr_cpu(scene_.volume(mode), view, o);
}

NccPeak CpuBackend::search(const ImageF& templ, const RectI& candidates, double exclusion_px, ImageF* map_out) {
    const NccMap map = ncc_map(target_, templ, candidates, opts_.ncc);
    if (map_out) {
        *map_out = ImageF(map.width, map.height);
        for (std::size_t i = 0; i < map.cc.size(); ++i) map_out->px[i] = float(map.cc[i]);
    }
    return find_peak(map, exclusion_px);
}

}  // namespace lt
