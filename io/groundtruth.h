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

// Header line of column names in any order; index, angle_deg, u_px, v_px are required,
// time_s, x_mm..z_mm, dx_mm..dz_mm optional (0 when absent), other columns ignored. Blank
// lines are skipped; a wrong field count, a bad or non-finite number or a non-integer index
// is an InputError naming the line. At least one data row is required.
std::vector<GroundTruthRow> read_groundtruth_csv(const std::string& path);
// Atomic; header index,angle_deg,time_s,u_px,v_px,x_mm,y_mm,z_mm,dx_mm,dy_mm,dz_mm, %.17g.
// Non-finite values throw std::invalid_argument (the reader would refuse them).
void write_groundtruth_csv(const std::string& path, const std::vector<GroundTruthRow>& rows);

}  // namespace lt
