#include "tracking/anatomy_predictor.h"

#include <algorithm>
#include <vector>

namespace lt {

void AnatomyPredictor::add(glm::dvec2 shift_px) {
    recent_.push_back(shift_px);
    if (recent_.size() > history_) recent_.pop_front();
    std::vector<double> xs, ys;
    for (const glm::dvec2& h : recent_) {
        xs.push_back(h.x);
        ys.push_back(h.y);
    }
    std::nth_element(xs.begin(), xs.begin() + xs.size() / 2, xs.end());
    std::nth_element(ys.begin(), ys.begin() + ys.size() / 2, ys.end());
    predicted_ = glm::dvec2(xs[xs.size() / 2], ys[ys.size() / 2]);
}

}  // namespace lt
