// RTK's geometry XML (rtk::ThreeDCircularProjectionGeometry, documentation/docs/Geometry.md of
// RTK), read with its projection images and written, mapped exactly to our geometry.
//
// RTK's fixed frame is IEC 61217's: x = our x (patient left), y = our z (superior),
// z = −our y (anterior); its GantryAngle is ours (source at iso + SID·(sin θ, 0, cos θ) in
// RTK's frame = iso + SAD·(sin θ, −cos θ, 0) in ours). Its detector u axis is our û, its v
// axis RTK's y = our −v̂, so ProjectionOffsetX = offset_u, ProjectionOffsetY = −offset_v, and
// an RTK projection image (row index along +v) is our image upside down (flip_rows).
// SourceToIsocenterDistance = sad_mm, SourceToDetectorDistance = sid_mm.
//
// Refused by name (no equivalent in our geometry): a non-zero OutOfPlaneAngle, InPlaneAngle,
// SourceOffsetX, SourceOffsetY or RadiusCylindricalDetector, SourceToDetectorDistance 0
// (parallel beam), distances that differ between projections, a <Matrix> that does not match
// the parameters, an unknown element, a version other than 2 or 3. Collimation* elements are
// read and ignored (they mask the data, they do not move it). The isocentre is RTK's origin.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "core/geometry.h"

namespace lt {

// True when `path` is an XML file whose root element is <RTKThreeDCircularGeometry>.
bool is_rtk_geometry_file(const std::string& path);

// `projection_files`: MetaImage files of line integrals (2D images or 3D stacks, whose slices
// are consecutive projections), or the vendor frames RTK reads directly (.his, .hnd, .xim;
// converted as RTK's projections reader does: .his as io/vendor_frames.h, .hnd/.xim with its
// I0 of 139000 counts), as many projections in all as the XML has <Projection>s, all of one
// kind and size. The detector comes from the first file's header (size, spacing; vendor frames
// as RTK's readers: centred, .his pixel 409.6 mm / size); a MetaImage origin off the centre moves
// the detector centre accordingly; a rotated image direction is refused.
CbctGeometry read_rtk_geometry(const std::string& xml_path, const std::vector<std::string>& projection_files);
// The .mha/.mhd files beside the XML, sorted by name (RTK's tools take a folder + pattern); when
// there are none, the .his, else .hnd, else .xim files there.
std::vector<std::string> rtk_projection_files_beside(const std::string& xml_path);

// Atomic write. std::invalid_argument for what RTK cannot hold: an isocentre other than the
// origin, non-finite numbers, no projection.
void write_rtk_geometry(const std::string& path, const CbctGeometry& g);

// RTK's 3x4 projection matrix (row-major) of one projection without source offsets or in/out of
// plane angles.
std::array<double, 12> rtk_projection_matrix(double sad_mm, double sdd_mm, double gantry_deg, double offset_x_mm,
                                             double offset_y_mm);

}  // namespace lt
