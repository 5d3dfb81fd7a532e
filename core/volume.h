// A 3D voxel grid in DICOM LPS patient coordinates (mm).
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "core/huge_pages.h"

namespace lt {

// Placement of a voxel grid: index (i, j, k) -> world = origin + D * (spacing ∘ ijk),
// D's columns being the unit axis directions (MetaImage TransformMatrix, column-wise).
struct GridGeometry {
    std::array<int, 3> size{0, 0, 0};           // voxels along i, j, k
    glm::dvec3 origin_mm{0.0};                    // centre of voxel (0,0,0)
    glm::dvec3 spacing_mm{1.0};
    glm::dmat3 direction{1.0};                    // columns: i, j, k axes in world

    std::size_t voxel_count() const {
        return std::size_t(size[0]) * std::size_t(size[1]) * std::size_t(size[2]);
    }
    glm::dvec3 index_to_world(const glm::dvec3& ijk) const {
        return origin_mm + direction * (spacing_mm * ijk);
    }
    glm::dvec3 world_to_index(const glm::dvec3& world_mm) const {
        return (glm::transpose(direction) * (world_mm - origin_mm)) / spacing_mm;
    }
    // Same size and placement, to a tolerance in mm (origin/spacing) and in direction cosines.
    bool same_grid(const GridGeometry& o, double tol_mm = 1e-3) const;
};

template <class T>
struct Volume {
    GridGeometry grid;
    std::vector<T> voxels;  // i fastest, then j, then k

    Volume() = default;
    explicit Volume(const GridGeometry& g, T fill = T{}) : grid(g), voxels(huge_vector(g.voxel_count(), fill)) {}

    std::size_t index(int i, int j, int k) const {
        return (std::size_t(k) * std::size_t(grid.size[1]) + std::size_t(j)) * std::size_t(grid.size[0]) +
               std::size_t(i);
    }
    T& at(int i, int j, int k) { return voxels[index(i, j, k)]; }
    const T& at(int i, int j, int k) const { return voxels[index(i, j, k)]; }
};

using VolumeF = Volume<float>;      // HU, or mu in 1/mm once converted
using VolumeU8 = Volume<std::uint8_t>;  // labels: non-zero = tumour

}  // namespace lt
