// Where the first search expects the anatomy: the anatomy is static up to setup shifts, so the
// prediction is the median of the recent trusted shifts (per axis), and slow drift of single
// matches cannot walk the constrained search away.
#pragma once
#include <cstddef>
#include <deque>

#include <glm/glm.hpp>

namespace lt {

class AnatomyPredictor {
public:
    explicit AnatomyPredictor(int history) : history_(std::size_t(history < 1 ? 1 : history)) {}
    // Forgets the history (a trusted full search starts a new one); the prediction stays until the next add.
    void restart() { recent_.clear(); }
    void add(glm::dvec2 shift_px);
    glm::dvec2 predicted_px() const { return predicted_; }

private:
    std::size_t history_;
    std::deque<glm::dvec2> recent_;  // newest last
    glm::dvec2 predicted_{0.0};
};

}  // namespace lt
