// DICOM files through DCMTK, behind a small interface of our own so that no header outside
// io/*.cpp sees DCMTK (it is linked PRIVATE to lt_io). Used by the CT series reader and the
// RTSTRUCT reader; every problem is an InputError naming the file.
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

class DcmFileFormat;
class DcmItem;

namespace lt::dicom {

struct Tag {
    std::uint16_t group, element;
    const char* name;  // the keyword of the standard's data dictionary, for messages
};
std::string tag_text(const Tag& t);  // "ImagePositionPatient (0020,0032)"

// The tags we read (PS3.6 keywords).
namespace tags {
inline constexpr Tag ImageType{0x0008, 0x0008, "ImageType"};
inline constexpr Tag SopClassUid{0x0008, 0x0016, "SOPClassUID"};
inline constexpr Tag Modality{0x0008, 0x0060, "Modality"};
inline constexpr Tag SeriesDescription{0x0008, 0x103e, "SeriesDescription"};
inline constexpr Tag PatientId{0x0010, 0x0020, "PatientID"};
inline constexpr Tag GantryDetectorTilt{0x0018, 0x1120, "GantryDetectorTilt"};
inline constexpr Tag SeriesInstanceUid{0x0020, 0x000e, "SeriesInstanceUID"};
inline constexpr Tag ImagePositionPatient{0x0020, 0x0032, "ImagePositionPatient"};
inline constexpr Tag ImageOrientationPatient{0x0020, 0x0037, "ImageOrientationPatient"};
inline constexpr Tag FrameOfReferenceUid{0x0020, 0x0052, "FrameOfReferenceUID"};
inline constexpr Tag SamplesPerPixel{0x0028, 0x0002, "SamplesPerPixel"};
inline constexpr Tag PhotometricInterpretation{0x0028, 0x0004, "PhotometricInterpretation"};
inline constexpr Tag NumberOfFrames{0x0028, 0x0008, "NumberOfFrames"};
inline constexpr Tag Rows{0x0028, 0x0010, "Rows"};
inline constexpr Tag Columns{0x0028, 0x0011, "Columns"};
inline constexpr Tag PixelSpacing{0x0028, 0x0030, "PixelSpacing"};
inline constexpr Tag BitsAllocated{0x0028, 0x0100, "BitsAllocated"};
inline constexpr Tag BitsStored{0x0028, 0x0101, "BitsStored"};
inline constexpr Tag HighBit{0x0028, 0x0102, "HighBit"};
inline constexpr Tag PixelRepresentation{0x0028, 0x0103, "PixelRepresentation"};
inline constexpr Tag RescaleIntercept{0x0028, 0x1052, "RescaleIntercept"};
inline constexpr Tag RescaleSlope{0x0028, 0x1053, "RescaleSlope"};
inline constexpr Tag PixelData{0x7fe0, 0x0010, "PixelData"};
// RT Structure Set
inline constexpr Tag ReferencedFrameOfReferenceSequence{0x3006, 0x0010, "ReferencedFrameOfReferenceSequence"};
inline constexpr Tag StructureSetRoiSequence{0x3006, 0x0020, "StructureSetROISequence"};
inline constexpr Tag RoiNumber{0x3006, 0x0022, "ROINumber"};
inline constexpr Tag ReferencedFrameOfReferenceUid{0x3006, 0x0024, "ReferencedFrameOfReferenceUID"};
inline constexpr Tag RoiName{0x3006, 0x0026, "ROIName"};
inline constexpr Tag RoiContourSequence{0x3006, 0x0039, "ROIContourSequence"};
inline constexpr Tag ContourSequence{0x3006, 0x0040, "ContourSequence"};
inline constexpr Tag ContourGeometricType{0x3006, 0x0042, "ContourGeometricType"};
inline constexpr Tag NumberOfContourPoints{0x3006, 0x0046, "NumberOfContourPoints"};
inline constexpr Tag ContourData{0x3006, 0x0050, "ContourData"};
inline constexpr Tag ReferencedRoiNumber{0x3006, 0x0084, "ReferencedROINumber"};
}  // namespace tags

// SOP classes (PS3.4 Annex B).
inline constexpr const char* kCtImageStorage = "1.2.840.10008.5.1.4.1.1.2";
inline constexpr const char* kEnhancedCtImageStorage = "1.2.840.10008.5.1.4.1.1.2.1";
inline constexpr const char* kRtStructureSetStorage = "1.2.840.10008.5.1.4.1.1.481.3";

// True when the file has the DICOM Part 10 signature: "DICM" after a 128-byte preamble.
bool has_dicom_magic(const std::string& path);

// A view of one data set or sequence item of an open File (valid while the File lives).
class Item {
public:
    Item(DcmItem* item, const std::string* path) : item_(item), path_(path) {}

    bool has(const Tag& t) const;  // present with a value
    // Absent or empty: "" (trailing padding spaces removed).
    std::string str(const Tag& t) const;
    // InputError "missing required tag ..." when absent or empty.
    std::string required_str(const Tag& t) const;
    // An unsigned short (US) or integer string (IS) value; nullopt when absent.
    std::optional<long> integer(const Tag& t) const;
    long required_integer(const Tag& t) const;
    // Decimal string (DS) values, all of them, each finite (InputError otherwise). Empty when absent.
    std::vector<double> numbers(const Tag& t) const;
    // Exactly `count` values (InputError naming the tag otherwise, or when absent).
    std::vector<double> required_numbers(const Tag& t, std::size_t count) const;
    // The items of a sequence (empty when absent).
    std::vector<Item> sequence(const Tag& t) const;

    const std::string& path() const { return *path_; }
    [[noreturn]] void fail(const std::string& problem) const;

private:
    DcmItem* item_;
    const std::string* path_;
};

// The raw pixel samples of a single-frame image, one value per pixel (sign and BitsStored
// applied), after checking the PixelData length against Rows x Columns x BitsAllocated.
struct PixelFormat {
    int rows = 0, cols = 0;
    int bits_allocated = 16, bits_stored = 16, high_bit = 15;
    bool is_signed = false;
};

class File {
public:
    // Opens and parses the file. `lazy`: values longer than 4 KiB (the pixel data) are read
    // from the file only when asked for. InputError for a missing signature, an unreadable or
    // truncated file (with DCMTK's reason).
    explicit File(const std::string& path, bool lazy = true);
    ~File();
    File(const File&) = delete;
    File& operator=(const File&) = delete;

    Item dataset() const;
    const std::string& path() const { return path_; }
    // The data set's SOPClassUID, else the meta header's MediaStorageSOPClassUID (a DICOMDIR
    // has only the latter); InputError when neither is there.
    std::string sop_class() const;
    std::string transfer_syntax() const;  // its name, e.g. "Little Endian Explicit"
    bool encapsulated() const;            // a compressed transfer syntax
    // Pixel samples as integers (row-major), checked against `fmt`. Compressed pixel data
    // (RLE, JPEG, JPEG-LS) is decoded first; InputError when it cannot be.
    std::vector<std::int32_t> pixel_samples(const PixelFormat& fmt) const;

private:
    std::string path_;
    std::unique_ptr<DcmFileFormat> file_;
};

// The pixel format of a data set: SamplesPerPixel 1, MONOCHROME2, BitsAllocated 8 or 16,
// HighBit = BitsStored - 1, a single frame (InputError otherwise).
PixelFormat read_pixel_format(const Item& ds);

}  // namespace lt::dicom
