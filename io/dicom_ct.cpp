#include "io/dicom_ct.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <map>
#include <optional>

#include "core/printable.h"
#include "io/dicom_dataset.h"

namespace lt {

namespace {

namespace fs = std::filesystem;
using dicom::tag_text;
namespace tags = dicom::tags;

// Tolerances on what DS strings carry (6 decimals is common; some systems write 2-3).
constexpr double kDirectionTol = 1e-3;  // direction cosines: unit length, orthogonality, same across slices
constexpr double kSpacingRelTol = 1e-3;  // pixel spacing across slices
constexpr double kGapAbsTolMm = 0.01, kGapRelTol = 0.01;  // slice gaps against their median
constexpr double kTiltTolDeg = 0.01;
constexpr double kMaxCoordinateMm = 1e5, kMaxSpacingMm = 1e3;  // sanity: keeps every difference finite
constexpr double kShearStepTolMm = 0.02, kShearTotalTolMm = 0.1;  // in-plane offsets of slice origins

struct SliceHeader {
    std::string path, series_uid, description, patient_id, frame_of_reference_uid;
    glm::dvec3 position{0.0}, row_dir{0.0}, col_dir{0.0};
    double row_spacing_mm = 0.0, col_spacing_mm = 0.0;  // PixelSpacing: between rows, between columns
    double slope = 1.0, intercept = 0.0, tilt_deg = 0.0;
    dicom::PixelFormat pixels;
};

struct FileEntry {
    std::string path;
    std::optional<SliceHeader> header;  // a CT slice
    std::exception_ptr error;           // a CT slice whose header is wrong (thrown if its series is chosen)
    std::string series_uid;
};

std::string mm(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3f", v);
    return buf;
}

SliceHeader read_header(const dicom::Item& ds) {
    SliceHeader h;
    h.path = ds.path();
    h.series_uid = ds.required_str(tags::SeriesInstanceUid);
    h.description = ds.str(tags::SeriesDescription);
    h.patient_id = ds.str(tags::PatientId);
    h.frame_of_reference_uid = ds.required_str(tags::FrameOfReferenceUid);
    const auto ipp = ds.required_numbers(tags::ImagePositionPatient, 3);
    h.position = {ipp[0], ipp[1], ipp[2]};
    for (double v : ipp)
        if (std::abs(v) > kMaxCoordinateMm) ds.fail(tag_text(tags::ImagePositionPatient) + " lies beyond 100 m");
    const auto iop = ds.required_numbers(tags::ImageOrientationPatient, 6);
    const glm::dvec3 r{iop[0], iop[1], iop[2]}, c{iop[3], iop[4], iop[5]};
    if (std::abs(glm::length(r) - 1.0) > kDirectionTol || std::abs(glm::length(c) - 1.0) > kDirectionTol ||
        std::abs(glm::dot(r, c)) > kDirectionTol)
        ds.fail(tag_text(tags::ImageOrientationPatient) + " is not two orthogonal unit vectors");
    // Re-orthonormalised: the grid's direction must be exactly orthonormal.
    h.row_dir = glm::normalize(r);
    h.col_dir = glm::normalize(c - glm::dot(c, h.row_dir) * h.row_dir);
    const auto ps = ds.required_numbers(tags::PixelSpacing, 2);
    if (!(ps[0] > 0.0) || !(ps[1] > 0.0) || ps[0] > kMaxSpacingMm || ps[1] > kMaxSpacingMm)
        ds.fail(tag_text(tags::PixelSpacing) + " must be positive and at most 1 m");
    h.row_spacing_mm = ps[0];
    h.col_spacing_mm = ps[1];
    h.slope = ds.required_numbers(tags::RescaleSlope, 1)[0];
    h.intercept = ds.required_numbers(tags::RescaleIntercept, 1)[0];
    if (h.slope == 0.0) ds.fail(tag_text(tags::RescaleSlope) + " is 0");
    if (const auto tilt = ds.numbers(tags::GantryDetectorTilt); !tilt.empty()) h.tilt_deg = tilt[0];
    h.pixels = dicom::read_pixel_format(ds);
    return h;
}

std::string series_list(const std::map<std::string, std::vector<const FileEntry*>>& series) {
    std::string s;
    for (const auto& [uid, files] : series) {
        std::string desc;
        for (const FileEntry* f : files)
            if (f->header && !f->header->description.empty()) desc = f->header->description;
        if (!s.empty()) s += "; ";
        s += excerpt(uid) + " '" + excerpt(desc) + "' (" + std::to_string(files.size()) + " slices)";
    }
    return s;
}

// The slice gaps along the normal: even, no missing slice, no tilt. Returns the mean gap.
double check_stacking(const std::vector<SliceHeader>& slices, const std::vector<double>& s, const glm::dvec3& normal,
                      const std::string& dir) {
    const std::size_t n = slices.size();
    std::vector<double> gaps(n - 1);
    for (std::size_t k = 0; k + 1 < n; ++k) {
        gaps[k] = s[k + 1] - s[k];
        if (gaps[k] < kGapAbsTolMm)
            throw InputError(dir, "two slices at the same position (" + mm(s[k]) + " mm along the normal): " +
                                      slices[k].path + " and " + slices[k + 1].path);
    }
    // The lower median: with one slice missing out of three, the gaps (s, 2s) give s.
    std::vector<double> sorted = gaps;
    const std::size_t mid = (sorted.size() - 1) / 2;
    std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(mid), sorted.end());
    const double median = sorted[mid];
    const double tol = std::max(kGapAbsTolMm, kGapRelTol * median);
    // Gantry tilt: slice origins offset within the slice plane, from one slice to the next (beyond
    // what a few decimals of DS rounding explain) or accumulated over the stack (a small tilt).
    auto sheared = [&](std::size_t a, std::size_t b, double tol_mm) {
        const glm::dvec3 d = slices[b].position - slices[a].position;
        const double along = glm::dot(d, normal), across = glm::length(d - along * normal);
        if (!(across > tol_mm)) return;
        const double angle_deg = std::atan2(across, std::abs(along)) * 180.0 / M_PI;
        throw InputError(dir, "gantry tilt: the slice positions do not stack along the slice normal (sheared by " +
                                  mm(angle_deg) + " deg between " + slices[a].path + " and " + slices[b].path + ")");
    };
    for (std::size_t k = 0; k + 1 < n; ++k) sheared(k, k + 1, std::max(kShearStepTolMm, kGapRelTol * median));
    sheared(0, n - 1, kShearTotalTolMm);
    for (std::size_t k = 0; k + 1 < n; ++k) {
        const double g = gaps[k];
        if (std::abs(g - median) <= tol) continue;
        const double m = std::round(g / median);
        const std::string where = " between " + mm(s[k]) + " and " + mm(s[k + 1]) + " mm along the normal (" +
                                  slices[k].path + ", " + slices[k + 1].path + ")";
        if (m >= 2.0 && std::abs(g - m * median) <= tol * m)
            throw InputError(dir, "missing slices: " + std::to_string(int(m) - 1) + " slice(s) missing" + where +
                                      ": a gap of " + mm(g) + " mm where the spacing is " + mm(median) + " mm");
        throw InputError(dir, "uneven slice spacing: a gap of " + mm(g) + " mm" + where + ", the median gap is " +
                                  mm(median) + " mm");
    }
    return (s[n - 1] - s[0]) / double(n - 1);
}

}  // namespace

DicomCtSeries read_dicom_ct(const std::string& dir, const std::string& series_uid, std::size_t memory_cap_bytes) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw InputError(dir, "not a folder");
    std::vector<std::string> paths;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
        const std::string name = e.path().filename().string();
        if (name.empty() || name[0] == '.' || !e.is_regular_file()) continue;
        paths.push_back(e.path().string());
    }
    if (ec) throw InputError(dir, "cannot list the folder: " + ec.message());
    std::sort(paths.begin(), paths.end());  // deterministic messages only; slices are ordered by position

    // Pass 1: headers (pixel data left in the files).
    std::vector<FileEntry> entries;
    std::map<std::string, int> other_classes;
    for (const std::string& p : paths) {
        const dicom::File f(p);
        const dicom::Item ds = f.dataset();
        const std::string sop = f.sop_class();
        if (sop == dicom::kEnhancedCtImageStorage)
            ds.fail("an Enhanced (multi-frame) CT image: not supported, export the series as one CT image per slice");
        if (sop != dicom::kCtImageStorage) {
            const std::string modality = ds.str(tags::Modality);
            ++other_classes[modality.empty() ? sop : modality];
            continue;
        }
        // A scout (topogram) filed in the CT's series is not a slice of it.
        if (ds.str(tags::ImageType).find("LOCALIZER") != std::string::npos) {
            ++other_classes["CT localizer"];
            continue;
        }
        FileEntry entry;
        entry.path = p;
        entry.series_uid = ds.required_str(tags::SeriesInstanceUid);
        try {
            entry.header = read_header(ds);
        } catch (const InputError&) {
            entry.error = std::current_exception();
        }
        entries.push_back(std::move(entry));
    }
    if (entries.empty()) {
        std::string found;
        for (const auto& [what, count] : other_classes) found += (found.empty() ? "" : ", ") + std::to_string(count) + " " + what;
        throw InputError(dir, "no DICOM CT image in the folder" + (paths.empty() ? std::string(" (it is empty)")
                                                                                 : " (found " + (found.empty() ? "nothing" : found) + ")"));
    }
    std::map<std::string, std::vector<const FileEntry*>> series;
    for (const FileEntry& e : entries) series[e.series_uid].push_back(&e);
    std::string chosen = series_uid;
    if (chosen.empty()) {
        if (series.size() > 1)
            throw InputError(dir, "holds " + std::to_string(series.size()) +
                                      " CT series; choose one with --series UID: " + series_list(series));
        chosen = series.begin()->first;
    } else if (!series.count(chosen)) {
        throw InputError(dir, "no CT series with SeriesInstanceUID " + excerpt(chosen) + " (found: " + series_list(series) + ")");
    }

    std::vector<SliceHeader> slices;
    for (const FileEntry* e : series[chosen]) {
        if (e->error) std::rethrow_exception(e->error);
        slices.push_back(*e->header);
    }
    if (slices.size() < 2)
        throw InputError(dir, "the series has one slice: a planning CT needs at least two (" + slices[0].path + ")");

    // The slices must share a grid.
    const SliceHeader ref = slices[0];  // a copy: the slices are sorted below
    for (const SliceHeader& h : slices) {
        auto differs = [&](const std::string& what) {
            throw InputError(h.path, what + " differs from " + ref.path + " of the same series");
        };
        if (h.pixels.rows != ref.pixels.rows || h.pixels.cols != ref.pixels.cols) differs("the image size (Rows, Columns)");
        if (std::abs(h.row_spacing_mm - ref.row_spacing_mm) > kSpacingRelTol * ref.row_spacing_mm ||
            std::abs(h.col_spacing_mm - ref.col_spacing_mm) > kSpacingRelTol * ref.col_spacing_mm)
            differs(tag_text(tags::PixelSpacing));
        if (glm::length(h.row_dir - ref.row_dir) > kDirectionTol || glm::length(h.col_dir - ref.col_dir) > kDirectionTol)
            differs(tag_text(tags::ImageOrientationPatient));
        if (h.frame_of_reference_uid != ref.frame_of_reference_uid) differs(tag_text(tags::FrameOfReferenceUid));
        if (std::abs(h.tilt_deg) > kTiltTolDeg)
            throw InputError(h.path, "gantry tilt of " + mm(h.tilt_deg) + " deg (" + tag_text(tags::GantryDetectorTilt) +
                                         "): tilted slices are not supported");
    }
    const glm::dvec3 normal = glm::cross(ref.row_dir, ref.col_dir);
    std::sort(slices.begin(), slices.end(), [&](const SliceHeader& a, const SliceHeader& b) {
        return glm::dot(a.position, normal) < glm::dot(b.position, normal);
    });
    std::vector<double> s(slices.size());
    for (std::size_t k = 0; k < slices.size(); ++k) s[k] = glm::dot(slices[k].position, normal);
    const double gap_mm = check_stacking(slices, s, normal, dir);

    GridGeometry g;
    g.size = {ref.pixels.cols, ref.pixels.rows, int(slices.size())};
    g.spacing_mm = {ref.col_spacing_mm, ref.row_spacing_mm, gap_mm};
    g.origin_mm = slices[0].position;
    g.direction = glm::dmat3(ref.row_dir, ref.col_dir, normal);
    const double bytes = double(g.voxel_count()) * sizeof(float);
    if (bytes > double(memory_cap_bytes))
        throw InputError(dir, "a CT of " + std::to_string(g.size[0]) + " x " + std::to_string(g.size[1]) + " x " +
                                  std::to_string(g.size[2]) + " voxels needs " + mm(bytes / double(1 << 30)) +
                                  " GiB, over the memory cap of " + mm(double(memory_cap_bytes) / double(1 << 30)) +
                                  " GiB");

    // Pass 2: the pixels, slice by slice into the volume.
    DicomCtSeries out;
    out.hu = VolumeF(g);
    out.series_uid = chosen;
    out.series_description = ref.description;
    out.patient_id = ref.patient_id;
    out.frame_of_reference_uid = ref.frame_of_reference_uid;
    const std::size_t per_slice = std::size_t(g.size[0]) * std::size_t(g.size[1]);
    for (std::size_t k = 0; k < slices.size(); ++k) {
        const dicom::File f(slices[k].path);
        const std::vector<std::int32_t> raw = f.pixel_samples(slices[k].pixels);
        float* dst = out.hu.voxels.data() + k * per_slice;
        for (std::size_t i = 0; i < per_slice; ++i)
            dst[i] = float(slices[k].slope * double(raw[i]) + slices[k].intercept);
    }
    return out;
}

}  // namespace lt
