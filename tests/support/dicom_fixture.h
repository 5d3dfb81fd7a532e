// DICOM files built byte by byte from the published layout (PS3.10 7.1: a 128-byte preamble,
// "DICM", the File Meta group in explicit VR little endian; PS3.5 7.1: data elements, 7.5:
// sequences of undefined length), not through DCMTK's writer: the reader under test and the
// fixtures share no code, so a mistake in one is not mirrored in the other.
#pragma once
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>


namespace lt::test::dcm {

// The elements of one data set or sequence item, kept in ascending tag order.
class DataSet {
public:
    DataSet& str(std::uint16_t g, std::uint16_t e, const char* vr, const std::string& value);
    DataSet& us(std::uint16_t g, std::uint16_t e, std::uint16_t value);
    DataSet& raw(std::uint16_t g, std::uint16_t e, const char* vr, const std::string& bytes);  // OB/OW value
    DataSet& seq(std::uint16_t g, std::uint16_t e, const std::vector<DataSet>& items);
    // Encapsulated pixel data (PS3.5 A.4): OB of undefined length, an empty offset table, one fragment.
    DataSet& encapsulated(std::uint16_t g, std::uint16_t e, const std::string& fragment);
    DataSet& remove(std::uint16_t g, std::uint16_t e);
    std::string value(std::uint16_t g, std::uint16_t e) const;  // a string element's value, padding removed
    // The encoded elements (explicit or implicit VR, little endian).
    std::string encode(bool explicit_vr) const;

private:
    struct Element {
        std::string vr, value;  // value already padded to even length (strings), or bytes
        std::vector<DataSet> items;
        bool is_seq = false, is_encapsulated = false;
    };
    std::map<std::uint32_t, Element> elements_;
};

inline constexpr const char* kExplicitLittle = "1.2.840.10008.1.2.1";
inline constexpr const char* kImplicitLittle = "1.2.840.10008.1.2";
inline constexpr const char* kJpegLossless = "1.2.840.10008.1.2.4.70";
inline constexpr const char* kCtImage = "1.2.840.10008.5.1.4.1.1.2";
inline constexpr const char* kRtStruct = "1.2.840.10008.5.1.4.1.1.481.3";

// Preamble, "DICM", meta group (with its group length), then the data set in `transfer_syntax`.
// `meta_sop_class`: the meta header's MediaStorageSOPClassUID when the data set has no SOPClassUID.
std::string part10(const DataSet& ds, const std::string& transfer_syntax = kExplicitLittle,
                   const std::string& meta_sop_class = "");
void write_bytes(const std::string& path, const std::string& bytes);

// "a\b\c" of numbers with enough digits.
std::string ds_values(const std::vector<double>& v);

// One CT slice: its header in the CT Image IOD's tags and int16 pixels (row-major).
struct CtSlice {
    std::string series_uid = "1.2.826.0.1.3680043.9.7777.1";
    std::string frame_of_reference_uid = "1.2.826.0.1.3680043.9.7777.2";
    std::string description = "Planning CT", patient_id = "PHANTOM-01";
    std::string image_type = "ORIGINAL\\PRIMARY\\AXIAL";
    std::string sop_instance_uid = "1.2.826.0.1.3680043.9.7777.3.1";
    int rows = 4, cols = 5, instance_number = 1;
    glm::dvec3 position{0.0};                            // ImagePositionPatient
    std::vector<double> orientation{1, 0, 0, 0, 1, 0};   // ImageOrientationPatient
    double row_spacing_mm = 1.0, col_spacing_mm = 1.0;   // PixelSpacing
    double slope = 1.0, intercept = 0.0;
    int bits_stored = 16;  // BitsAllocated is 16; HighBit = BitsStored - 1
    bool is_signed = true;
    std::optional<double> tilt_deg;
    std::vector<std::int16_t> pixels;                    // rows x cols, the 16-bit words as stored
};
DataSet ct_slice_dataset(const CtSlice& s);

// One contour of a structure set.
struct Contour {
    std::vector<glm::dvec3> points;  // patient coordinates, mm
    std::string type = "CLOSED_PLANAR";
    std::optional<int> declared_points;  // NumberOfContourPoints when it should not be points.size()
};
struct Structure {
    int number = 1;
    std::string name;
    std::string frame_of_reference_uid = "1.2.826.0.1.3680043.9.7777.2";
    std::vector<Contour> contours;
};
DataSet rtstruct_dataset(const std::vector<Structure>& structures,
                         const std::string& frame_of_reference_uid = "1.2.826.0.1.3680043.9.7777.2");

// ---- an independent writer: plastimatch ----

// `plastimatch convert --input CT --input-ss-img SS --input-ss-list LIST --output-dicom DIR
// [extra]`, then every file of DIR renamed to a shuffled meaningless name ("f<n>"), so that
// neither the name order nor anything in the names tells the slice order. Returns the
// RTSTRUCT's new path. std::runtime_error when plastimatch fails.
std::string plastimatch_dicom(const std::string& ct_mha, const std::string& ss_img, const std::string& ss_list,
                              const std::string& dir, const std::string& extra_args = "", unsigned seed = 1);

}  // namespace lt::test::dcm
