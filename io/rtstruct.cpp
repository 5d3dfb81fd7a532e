#include "io/rtstruct.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "core/errors.h"
#include "core/printable.h"
#include "io/dicom_dataset.h"

namespace lt {

namespace {

using dicom::tag_text;
namespace tags = dicom::tags;

struct Roi {
    long number = 0;
    std::string name, frame_of_reference_uid;
};

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

std::string fmt_mm(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3f", v);
    return buf;
}

void require_rtstruct(const dicom::File& f) {
    const dicom::Item ds = f.dataset();
    const std::string sop = f.sop_class();
    if (sop != dicom::kRtStructureSetStorage)
        ds.fail("not an RTSTRUCT (SOPClassUID " + excerpt(sop) + ", Modality '" + excerpt(ds.str(tags::Modality)) + "')");
}

std::vector<Roi> read_rois(const dicom::Item& ds) {
    std::vector<Roi> rois;
    for (const dicom::Item& it : ds.sequence(tags::StructureSetRoiSequence)) {
        Roi r;
        r.number = it.required_integer(tags::RoiNumber);
        r.name = it.str(tags::RoiName);
        r.frame_of_reference_uid = it.str(tags::ReferencedFrameOfReferenceUid);
        rois.push_back(r);
    }
    if (rois.empty()) ds.fail("no structure in the file (" + tag_text(tags::StructureSetRoiSequence) + " is empty or missing)");
    return rois;
}

std::string name_list(const std::vector<Roi>& rois) {
    std::vector<std::string> names;
    for (const Roi& r : rois) names.push_back(r.name);
    return quoted_list(names);
}

// Even-odd fill of the polygons of one slice (index coordinates i, j) at the voxel centres.
void fill_slice(const std::vector<std::vector<glm::dvec2>>& polygons, VolumeU8& mask, int k) {
    const int nx = mask.grid.size[0], ny = mask.grid.size[1];
    std::vector<double> xs;
    for (int j = 0; j < ny; ++j) {
        const double y = double(j);
        xs.clear();
        for (const auto& poly : polygons) {
            for (std::size_t a = 0; a < poly.size(); ++a) {
                const glm::dvec2 p = poly[a], q = poly[(a + 1) % poly.size()];
                if ((p.y > y) == (q.y > y)) continue;  // half-open: a vertex on the scan line counts once
                xs.push_back(p.x + (y - p.y) * (q.x - p.x) / (q.y - p.y));
            }
        }
        std::sort(xs.begin(), xs.end());
        for (std::size_t c = 0; c + 1 < xs.size(); c += 2) {
            // Clamped in double first: a contour may reach far outside the grid.
            const int i0 = int(std::max(0.0, std::ceil(xs[c])));
            const int i1 = int(std::min(double(nx - 1), std::ceil(xs[c + 1]) - 1.0));
            for (int i = i0; i <= i1; ++i) mask.at(i, j, k) = 1;
        }
    }
}

}  // namespace

std::vector<std::string> rtstruct_structure_names(const std::string& path) {
    const dicom::File f(path, false);
    require_rtstruct(f);
    std::vector<std::string> names;
    for (const Roi& r : read_rois(f.dataset())) names.push_back(r.name);
    return names;
}

VolumeU8 read_rtstruct_mask(const std::string& path, const std::string& structure, const GridGeometry& ct_grid,
                            const std::string& ct_frame_of_reference_uid) {
    const dicom::File f(path, false);
    const dicom::Item ds = f.dataset();
    require_rtstruct(f);
    const std::vector<Roi> rois = read_rois(ds);
    std::vector<const Roi*> match;
    for (const Roi& r : rois)
        if (lower(r.name) == lower(structure)) match.push_back(&r);
    if (match.empty()) ds.fail("no structure '" + excerpt(structure) + "' (structures: " + name_list(rois) + ")");
    if (match.size() > 1) ds.fail(std::to_string(match.size()) + " structures are named '" + excerpt(structure) + "'");
    const Roi& roi = *match[0];

    // Its frame of reference: the ROI's own, else the file's only one.
    std::string roi_for = roi.frame_of_reference_uid;
    if (roi_for.empty()) {
        const auto refs = ds.sequence(tags::ReferencedFrameOfReferenceSequence);
        if (refs.size() == 1) roi_for = refs[0].str(tags::FrameOfReferenceUid);
    }
    if (roi_for.empty())
        ds.fail("structure '" + excerpt(roi.name) + "' names no frame of reference (" +
                tag_text(tags::ReferencedFrameOfReferenceUid) + ")");
    if (ct_frame_of_reference_uid.empty())
        ds.fail("the CT has no FrameOfReferenceUID to check the structure's (" + excerpt(roi_for) +
                ") against: give the DICOM CT series the RTSTRUCT was drawn on");
    if (roi_for != ct_frame_of_reference_uid)
        ds.fail("structure '" + excerpt(roi.name) + "' is in frame of reference " + excerpt(roi_for) + ", the CT in " +
                excerpt(ct_frame_of_reference_uid) + ": not drawn on this CT");

    const dicom::Item* contours_of = nullptr;
    const auto roi_contours = ds.sequence(tags::RoiContourSequence);
    for (const dicom::Item& it : roi_contours)
        if (it.integer(tags::ReferencedRoiNumber) == roi.number) contours_of = &it;
    if (!contours_of) ds.fail("structure '" + excerpt(roi.name) + "' has no contours (no " + tag_text(tags::RoiContourSequence) + " item)");

    const int nz = ct_grid.size[2];
    const double slice_tol_mm = std::max(0.01, 0.01 * ct_grid.spacing_mm.z);
    std::vector<std::vector<std::vector<glm::dvec2>>> per_slice(static_cast<std::size_t>(nz));
    int closed = 0, number = 0;
    for (const dicom::Item& c : contours_of->sequence(tags::ContourSequence)) {
        ++number;
        const std::string what = "contour " + std::to_string(number) + " of '" + excerpt(roi.name) + "'";
        if (c.str(tags::ContourGeometricType) != "CLOSED_PLANAR") continue;  // points and open lines bound no volume
        ++closed;
        const std::vector<double> xyz = c.numbers(tags::ContourData);
        if (xyz.size() % 3 != 0)
            ds.fail(what + ": " + tag_text(tags::ContourData) + " holds " + std::to_string(xyz.size()) +
                    " numbers, not a multiple of 3");
        const std::size_t n = xyz.size() / 3;
        if (const auto declared = c.integer(tags::NumberOfContourPoints); declared && std::size_t(*declared) != n)
            ds.fail(what + ": " + tag_text(tags::NumberOfContourPoints) + " is " + std::to_string(*declared) +
                    " but " + tag_text(tags::ContourData) + " holds " + std::to_string(n) + " points");
        if (n < 3) ds.fail(what + " has " + std::to_string(n) + " point(s); a closed contour needs 3");
        std::vector<glm::dvec3> ijk(n);
        double k_mean = 0.0;
        for (std::size_t p = 0; p < n; ++p) {
            ijk[p] = ct_grid.world_to_index({xyz[3 * p], xyz[3 * p + 1], xyz[3 * p + 2]});
            k_mean += ijk[p].z / double(n);
        }
        const double k = std::round(k_mean);
        double worst_mm = 0.0;
        for (const glm::dvec3& q : ijk) worst_mm = std::max(worst_mm, std::abs(q.z - k) * ct_grid.spacing_mm.z);
        if (!(worst_mm <= slice_tol_mm))  // NaN-safe: coordinates far beyond the grid
            ds.fail(what + " is off the CT's slice planes: a point lies " + fmt_mm(worst_mm) +
                    " mm from the slice it is drawn on (tolerance " + fmt_mm(slice_tol_mm) + " mm)");
        if (!(k >= 0.0 && k <= double(nz - 1)))
            ds.fail(what + " lies outside the CT's slices (at slice index " + fmt_mm(k_mean) + " of 0.." +
                    std::to_string(nz - 1) + ")");
        std::vector<glm::dvec2> poly(n);
        for (std::size_t p = 0; p < n; ++p) poly[p] = {ijk[p].x, ijk[p].y};
        per_slice[std::size_t(k)].push_back(std::move(poly));
    }
    if (closed == 0) ds.fail("structure '" + excerpt(roi.name) + "' has no CLOSED_PLANAR contour");

    VolumeU8 mask(ct_grid, 0);
    for (int k = 0; k < nz; ++k)
        if (!per_slice[std::size_t(k)].empty()) fill_slice(per_slice[std::size_t(k)], mask, k);
    if (std::none_of(mask.voxels.begin(), mask.voxels.end(), [](std::uint8_t v) { return v != 0; }))
        ds.fail("structure '" + excerpt(roi.name) + "' covers no voxel centre of the CT");
    return mask;
}

}  // namespace lt
