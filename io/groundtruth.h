// groundtruth.csv: per projection, where the tumour really was (written by `synth`).
#pragma once
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace lt {

struct GroundTruthRow {
    int index = 0;
    double angle_deg = 0.0;
    double time_s = 0.0;
    double u_px = 0.0, v_px = 0.0;          // projected tumour centroid, detector pixels
    glm::dvec3 tumor_mm{0.0};               // 3D centroid in patient coordinates
    glm::dvec3 displacement_mm{0.0};        // from the planning (reference) position
};

std::vector<GroundTruthRow> read_groundtruth_csv(const std::string& path);  // InputError on bad rows
void write_groundtruth_csv(const std::string& path, const std::vector<GroundTruthRow>& rows);

}  // namespace lt
