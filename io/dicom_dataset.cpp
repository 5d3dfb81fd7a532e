#include "io/dicom_dataset.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <stdexcept>

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcrledrg.h>
#include <dcmtk/dcmdata/dctk.h>
#include <dcmtk/dcmjpeg/djdecode.h>
#include <dcmtk/dcmjpls/djdecode.h>
#include <dcmtk/oflog/oflog.h>

#include "core/errors.h"
#include "core/printable.h"

namespace lt::dicom {

namespace {

DcmTagKey key(const Tag& t) { return DcmTagKey(t.group, t.element); }

// DCMTK logs its parser's complaints to stderr; we report one line per file ourselves. Its
// decoders (RLE, JPEG, JPEG-LS) live in a process-wide registry, filled once. Its data
// dictionary (a Debian file) names the VRs of implicit-VR files: without it nothing parses.
void init_dcmtk() {
    static std::once_flag once;
    std::call_once(once, [] {
        OFLog::configure(OFLogger::FATAL_LOG_LEVEL);
        DcmRLEDecoderRegistration::registerCodecs();
        DJDecoderRegistration::registerCodecs();
        DJLSDecoderRegistration::registerCodecs();
    });
    if (!dcmDataDict.isDictionaryLoaded())
        throw std::runtime_error("DCMTK's data dictionary is not loaded (" DCM_DICT_DEFAULT_PATH
                                 " missing? set DCMDICTPATH)");
}

std::string trimmed(std::string s) {
    while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
    std::size_t b = 0;
    while (b < s.size() && s[b] == ' ') ++b;
    return s.substr(b);
}

}  // namespace

std::string tag_text(const Tag& t) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "(%04x,%04x)", t.group, t.element);
    return std::string(t.name) + " " + buf;
}

bool has_dicom_magic(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    char head[132];
    if (!f.read(head, sizeof head)) return false;
    return head[128] == 'D' && head[129] == 'I' && head[130] == 'C' && head[131] == 'M';
}

// ---- Item -------------------------------------------------------------------------------

void Item::fail(const std::string& problem) const { throw InputError(*path_, problem); }

bool Item::has(const Tag& t) const {
    DcmElement* el = nullptr;
    return item_->findAndGetElement(key(t), el).good() && el && el->getLength() > 0;
}

std::string Item::str(const Tag& t) const {
    DcmElement* el = nullptr;
    if (item_->findAndGetElement(key(t), el).bad() || !el) return {};
    OFString s;
    if (el->getOFStringArray(s).bad()) return {};
    return trimmed(s.c_str());
}

std::string Item::required_str(const Tag& t) const {
    std::string s = str(t);
    if (s.empty()) fail("missing required tag " + tag_text(t));
    return s;
}

std::optional<long> Item::integer(const Tag& t) const {
    const std::string s = str(t);
    if (s.empty()) return std::nullopt;
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(s.c_str(), &end, 10);
    if (errno != 0 || end == s.c_str() || !trimmed(end).empty())
        fail(tag_text(t) + ": '" + excerpt(s) + "' is not an integer");
    return v;
}

long Item::required_integer(const Tag& t) const {
    const auto v = integer(t);
    if (!v) fail("missing required tag " + tag_text(t));
    return *v;
}

std::vector<double> Item::numbers(const Tag& t) const {
    const std::string s = str(t);
    std::vector<double> out;
    if (s.empty()) return out;
    std::size_t b = 0;
    while (b <= s.size()) {
        std::size_t e = s.find('\\', b);
        if (e == std::string::npos) e = s.size();
        const std::string part = trimmed(s.substr(b, e - b));
        char* end = nullptr;
        const double v = std::strtod(part.c_str(), &end);
        if (part.empty() || !trimmed(end).empty()) fail(tag_text(t) + ": '" + excerpt(part) + "' is not a number");
        if (!std::isfinite(v)) fail(tag_text(t) + ": value '" + excerpt(part) + "' is not finite");
        out.push_back(v);
        b = e + 1;
    }
    return out;
}

std::vector<double> Item::required_numbers(const Tag& t, std::size_t count) const {
    std::vector<double> v = numbers(t);
    if (v.empty()) fail("missing required tag " + tag_text(t));
    if (v.size() != count)
        fail(tag_text(t) + " has " + std::to_string(v.size()) + " values (expected " + std::to_string(count) + ")");
    return v;
}

std::vector<Item> Item::sequence(const Tag& t) const {
    std::vector<Item> out;
    DcmSequenceOfItems* seq = nullptr;
    if (item_->findAndGetSequence(key(t), seq).bad() || !seq) return out;
    for (unsigned long i = 0; i < seq->card(); ++i) out.emplace_back(seq->getItem(i), path_);
    return out;
}

// ---- File -------------------------------------------------------------------------------

File::File(const std::string& path, bool lazy) : path_(path), file_(std::make_unique<DcmFileFormat>()) {
    init_dcmtk();
    if (!has_dicom_magic(path)) {
        std::ifstream f(path, std::ios::binary);
        if (!f) throw InputError(path, "cannot open file");
        throw InputError(path, "not a DICOM file (no 'DICM' after the 128-byte preamble)");
    }
    const Uint32 max_read = lazy ? 4096 : DCM_MaxReadLength;
    const OFCondition c = file_->loadFile(path.c_str(), EXS_Unknown, EGL_noChange, max_read, ERM_fileOnly);
    if (c == EC_StreamNotifyClient) throw InputError(path, "truncated: the file ends inside a data element");
    if (c.bad()) throw InputError(path, std::string("unreadable DICOM file: ") + c.text());
}

File::~File() = default;

Item File::dataset() const { return Item(file_->getDataset(), &path_); }

std::string File::sop_class() const {
    std::string sop = dataset().str(tags::SopClassUid);
    if (sop.empty()) {
        OFString meta;
        if (file_->getMetaInfo()->findAndGetOFString(DCM_MediaStorageSOPClassUID, meta).good()) sop = trimmed(meta.c_str());
    }
    if (sop.empty()) dataset().fail("missing required tag " + tag_text(tags::SopClassUid));
    return sop;
}

std::string File::transfer_syntax() const { return DcmXfer(file_->getDataset()->getOriginalXfer()).getXferName(); }

bool File::encapsulated() const { return DcmXfer(file_->getDataset()->getOriginalXfer()).isEncapsulated(); }

std::vector<std::int32_t> File::pixel_samples(const PixelFormat& fmt) const {
    const Item ds = dataset();
    if (encapsulated()) {
        // Decoded in memory to the native representation; its size is Rows x Columns x
        // BitsAllocated, which the caller has checked against the memory cap.
        DcmDataset* d = file_->getDataset();
        const OFCondition c = d->chooseRepresentation(EXS_LittleEndianExplicit, nullptr);
        if (c.bad() || !d->canWriteXfer(EXS_LittleEndianExplicit))
            ds.fail("cannot decode the compressed pixel data (transfer syntax '" + excerpt(transfer_syntax()) + "'" +
                    (c.bad() ? std::string(": ") + c.text() : std::string()) +
                    "; RLE, JPEG and JPEG-LS are decoded, others must be decompressed first)");
    }
    DcmElement* el = nullptr;
    if (file_->getDataset()->findAndGetElement(DCM_PixelData, el).bad() || !el)
        ds.fail("missing required tag " + tag_text(tags::PixelData));
    const std::uint64_t n = std::uint64_t(fmt.rows) * std::uint64_t(fmt.cols);
    const std::uint64_t expected = n * std::uint64_t(fmt.bits_allocated / 8);
    const std::uint64_t length = el->getLength();
    // Odd byte counts are padded to even length (PS3.5 7.1.1).
    if (length != expected && !(expected % 2 == 1 && length == expected + 1))
        ds.fail("PixelData holds " + std::to_string(length) + " bytes, but Rows x Columns x BitsAllocated (" +
                std::to_string(fmt.rows) + " x " + std::to_string(fmt.cols) + " x " +
                std::to_string(fmt.bits_allocated) + ") needs " + std::to_string(expected));
    std::vector<std::int32_t> out(n);
    const std::uint32_t mask = (std::uint32_t(1) << fmt.bits_stored) - 1u;
    const std::int32_t sign_bit = std::int32_t(1) << (fmt.bits_stored - 1);
    auto sample = [&](std::uint32_t raw) {
        std::int32_t v = std::int32_t(raw & mask);
        if (fmt.is_signed && (v & sign_bit)) v -= std::int32_t(mask) + 1;
        return v;
    };
    // PixelData is DCMTK's OB/OW polymorph: either array view works whatever the VR it was stored with.
    if (fmt.bits_allocated == 16) {
        Uint16* words = nullptr;
        const OFCondition c = el->getUint16Array(words);  // reads the value from the file when lazy
        if (c.bad() || !words) ds.fail(std::string("cannot read PixelData: ") + c.text());
        for (std::uint64_t i = 0; i < n; ++i) out[i] = sample(words[i]);
    } else {
        Uint8* bytes = nullptr;
        const OFCondition c = el->getUint8Array(bytes);
        if (c.bad() || !bytes) ds.fail(std::string("cannot read PixelData: ") + c.text());
        for (std::uint64_t i = 0; i < n; ++i) out[i] = sample(bytes[i]);
    }
    return out;
}

PixelFormat read_pixel_format(const Item& ds) {
    PixelFormat f;
    const long spp = ds.required_integer(tags::SamplesPerPixel);
    if (spp != 1) ds.fail(tag_text(tags::SamplesPerPixel) + " is " + std::to_string(spp) + " (expected 1: a grey-level image)");
    const std::string photometric = ds.required_str(tags::PhotometricInterpretation);
    if (photometric != "MONOCHROME2")
        ds.fail(tag_text(tags::PhotometricInterpretation) + " is '" + excerpt(photometric) + "' (expected MONOCHROME2)");
    if (const auto frames = ds.integer(tags::NumberOfFrames); frames && *frames != 1)
        ds.fail(tag_text(tags::NumberOfFrames) + " is " + std::to_string(*frames) +
                " (multi-frame images are not supported: one slice per file)");
    const long rows = ds.required_integer(tags::Rows), cols = ds.required_integer(tags::Columns);
    if (rows < 1 || cols < 1 || rows > 65535 || cols > 65535)
        ds.fail("image size " + std::to_string(cols) + " x " + std::to_string(rows) + " (Columns x Rows) is invalid");
    f.rows = int(rows);
    f.cols = int(cols);
    const long alloc = ds.required_integer(tags::BitsAllocated);
    if (alloc != 8 && alloc != 16)
        ds.fail(tag_text(tags::BitsAllocated) + " is " + std::to_string(alloc) + " (expected 8 or 16)");
    const long stored = ds.required_integer(tags::BitsStored);
    if (stored < 1 || stored > alloc)
        ds.fail(tag_text(tags::BitsStored) + " is " + std::to_string(stored) + " (expected 1.." + std::to_string(alloc) + ")");
    const long high = ds.integer(tags::HighBit).value_or(stored - 1);
    if (high != stored - 1)
        ds.fail(tag_text(tags::HighBit) + " is " + std::to_string(high) + " (expected BitsStored - 1 = " +
                std::to_string(stored - 1) + ")");
    const long rep = ds.required_integer(tags::PixelRepresentation);
    if (rep != 0 && rep != 1) ds.fail(tag_text(tags::PixelRepresentation) + " is " + std::to_string(rep) + " (expected 0 or 1)");
    f.bits_allocated = int(alloc);
    f.bits_stored = int(stored);
    f.high_bit = int(high);
    f.is_signed = rep == 1;
    return f;
}

}  // namespace lt::dicom
