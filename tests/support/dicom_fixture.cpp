#include "support/dicom_fixture.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>

namespace lt::test::dcm {

namespace {

std::uint32_t tag_key(std::uint16_t g, std::uint16_t e) { return (std::uint32_t(g) << 16) | e; }

void put16(std::string& out, std::uint16_t v) {
    out.push_back(char(v & 0xff));
    out.push_back(char(v >> 8));
}
void put32(std::string& out, std::uint32_t v) {
    for (int b = 0; b < 4; ++b) out.push_back(char((v >> (8 * b)) & 0xff));
}

// PS3.5 7.1.2: these VRs have 2 reserved bytes and a 32-bit length in explicit VR.
bool long_form(const std::string& vr) {
    for (const char* v : {"OB", "OD", "OF", "OL", "OV", "OW", "SQ", "SV", "UC", "UN", "UR", "UT", "UV"})
        if (vr == v) return true;
    return false;
}

constexpr std::uint32_t kUndefinedLength = 0xffffffffu;

}  // namespace

DataSet& DataSet::str(std::uint16_t g, std::uint16_t e, const char* vr, const std::string& value) {
    Element el;
    el.vr = vr;
    el.value = value;
    if (el.value.size() % 2) el.value.push_back(el.vr == "UI" ? '\0' : ' ');  // PS3.5 6.2: even length
    elements_[tag_key(g, e)] = el;
    return *this;
}

DataSet& DataSet::us(std::uint16_t g, std::uint16_t e, std::uint16_t value) {
    Element el;
    el.vr = "US";
    put16(el.value, value);
    elements_[tag_key(g, e)] = el;
    return *this;
}

DataSet& DataSet::raw(std::uint16_t g, std::uint16_t e, const char* vr, const std::string& bytes) {
    Element el;
    el.vr = vr;
    el.value = bytes;
    if (el.value.size() % 2) el.value.push_back('\0');
    elements_[tag_key(g, e)] = el;
    return *this;
}

DataSet& DataSet::seq(std::uint16_t g, std::uint16_t e, const std::vector<DataSet>& items) {
    Element el;
    el.vr = "SQ";
    el.is_seq = true;
    el.items = items;
    elements_[tag_key(g, e)] = el;
    return *this;
}

DataSet& DataSet::encapsulated(std::uint16_t g, std::uint16_t e, const std::string& fragment) {
    Element el;
    el.vr = "OB";
    el.is_encapsulated = true;
    el.value = fragment;
    if (el.value.size() % 2) el.value.push_back('\0');
    elements_[tag_key(g, e)] = el;
    return *this;
}

DataSet& DataSet::remove(std::uint16_t g, std::uint16_t e) {
    elements_.erase(tag_key(g, e));
    return *this;
}

std::string DataSet::value(std::uint16_t g, std::uint16_t e) const {
    auto it = elements_.find(tag_key(g, e));
    if (it == elements_.end()) return {};
    std::string v = it->second.value;
    while (!v.empty() && (v.back() == '\0' || v.back() == ' ')) v.pop_back();
    return v;
}

std::string DataSet::encode(bool explicit_vr) const {
    std::string out;
    for (const auto& [key, el] : elements_) {
        put16(out, std::uint16_t(key >> 16));
        put16(out, std::uint16_t(key & 0xffff));
        const std::uint32_t length =
            el.is_seq || el.is_encapsulated ? kUndefinedLength : std::uint32_t(el.value.size());
        if (explicit_vr) {
            out += el.vr;
            if (long_form(el.vr)) {
                put16(out, 0);
                put32(out, length);
            } else {
                if (length > 0xffff) throw std::runtime_error("value too long for a short-form VR");
                put16(out, std::uint16_t(length));
            }
        } else {
            put32(out, length);
        }
        if (el.is_encapsulated) {
            put16(out, 0xfffe), put16(out, 0xe000), put32(out, 0);  // the basic offset table, empty
            put16(out, 0xfffe), put16(out, 0xe000), put32(out, std::uint32_t(el.value.size()));
            out += el.value;
            put16(out, 0xfffe), put16(out, 0xe0dd), put32(out, 0);
            continue;
        }
        if (!el.is_seq) {
            out += el.value;
            continue;
        }
        // PS3.5 7.5: items and the sequence of undefined length, closed by delimitation items.
        for (const DataSet& item : el.items) {
            put16(out, 0xfffe), put16(out, 0xe000), put32(out, kUndefinedLength);
            out += item.encode(explicit_vr);
            put16(out, 0xfffe), put16(out, 0xe00d), put32(out, 0);
        }
        put16(out, 0xfffe), put16(out, 0xe0dd), put32(out, 0);
    }
    return out;
}

std::string part10(const DataSet& ds, const std::string& transfer_syntax, const std::string& meta_sop_class) {
    DataSet meta;
    meta.raw(0x0002, 0x0001, "OB", std::string("\0\1", 2))
        .str(0x0002, 0x0002, "UI", meta_sop_class.empty() ? ds.value(0x0008, 0x0016) : meta_sop_class)
        .str(0x0002, 0x0003, "UI", ds.value(0x0008, 0x0018))
        .str(0x0002, 0x0010, "UI", transfer_syntax)
        .str(0x0002, 0x0012, "UI", "1.2.826.0.1.3680043.9.7777.99");
    const std::string meta_body = meta.encode(true);
    std::string out(128, '\0');
    out += "DICM";
    put16(out, 0x0002), put16(out, 0x0000);
    out += "UL";
    put16(out, 4);
    put32(out, std::uint32_t(meta_body.size()));
    out += meta_body;
    out += ds.encode(transfer_syntax != kImplicitLittle);
    return out;
}

void write_bytes(const std::string& path, const std::string& bytes) {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(bytes.data(), std::streamsize(bytes.size()));
    if (!f) throw std::runtime_error("cannot write " + path);
}

std::string ds_values(const std::vector<double>& v) {
    std::string s;
    for (std::size_t i = 0; i < v.size(); ++i) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.6g", v[i]);  // DS: at most 16 characters
        s += (i ? "\\" : "") + std::string(buf);
    }
    return s;
}

DataSet ct_slice_dataset(const CtSlice& s) {
    DataSet d;
    d.str(0x0008, 0x0008, "CS", s.image_type)
        .str(0x0008, 0x0016, "UI", kCtImage)
        .str(0x0008, 0x0018, "UI", s.sop_instance_uid)
        .str(0x0008, 0x0060, "CS", "CT")
        .str(0x0008, 0x103e, "LO", s.description)
        .str(0x0010, 0x0010, "PN", "Phantom^Test")
        .str(0x0010, 0x0020, "LO", s.patient_id)
        .str(0x0018, 0x5100, "CS", "HFS")
        .str(0x0020, 0x000d, "UI", "1.2.826.0.1.3680043.9.7777.4")
        .str(0x0020, 0x000e, "UI", s.series_uid)
        .str(0x0020, 0x0013, "IS", std::to_string(s.instance_number))
        .str(0x0020, 0x0032, "DS", ds_values({s.position.x, s.position.y, s.position.z}))
        .str(0x0020, 0x0037, "DS", ds_values(s.orientation))
        .str(0x0020, 0x0052, "UI", s.frame_of_reference_uid)
        .us(0x0028, 0x0002, 1)
        .str(0x0028, 0x0004, "CS", "MONOCHROME2")
        .us(0x0028, 0x0010, std::uint16_t(s.rows))
        .us(0x0028, 0x0011, std::uint16_t(s.cols))
        .str(0x0028, 0x0030, "DS", ds_values({s.row_spacing_mm, s.col_spacing_mm}))
        .us(0x0028, 0x0100, 16)
        .us(0x0028, 0x0101, std::uint16_t(s.bits_stored))
        .us(0x0028, 0x0102, std::uint16_t(s.bits_stored - 1))
        .us(0x0028, 0x0103, s.is_signed ? 1 : 0)
        .str(0x0028, 0x1052, "DS", ds_values({s.intercept}))
        .str(0x0028, 0x1053, "DS", ds_values({s.slope}));
    if (s.tilt_deg) d.str(0x0018, 0x1120, "DS", ds_values({*s.tilt_deg}));
    std::string px;
    for (std::int16_t v : s.pixels) put16(px, std::uint16_t(v));
    d.raw(0x7fe0, 0x0010, "OW", px);
    return d;
}

DataSet rtstruct_dataset(const std::vector<Structure>& structures, const std::string& frame_of_reference_uid) {
    DataSet d;
    d.str(0x0008, 0x0016, "UI", kRtStruct)
        .str(0x0008, 0x0018, "UI", "1.2.826.0.1.3680043.9.7777.5")
        .str(0x0008, 0x0060, "CS", "RTSTRUCT")
        .str(0x0010, 0x0020, "LO", "PHANTOM-01")
        .str(0x3006, 0x0002, "SH", "Test structures");
    d.seq(0x3006, 0x0010, {DataSet().str(0x0020, 0x0052, "UI", frame_of_reference_uid)});
    std::vector<DataSet> rois, roi_contours;
    for (const Structure& st : structures) {
        rois.push_back(DataSet()
                           .str(0x3006, 0x0022, "IS", std::to_string(st.number))
                           .str(0x3006, 0x0024, "UI", st.frame_of_reference_uid)
                           .str(0x3006, 0x0026, "LO", st.name));
        std::vector<DataSet> contours;
        for (const Contour& c : st.contours) {
            std::vector<double> xyz;
            for (const glm::dvec3& p : c.points) xyz.insert(xyz.end(), {p.x, p.y, p.z});
            contours.push_back(DataSet()
                                   .str(0x3006, 0x0042, "CS", c.type)
                                   .str(0x3006, 0x0046, "IS", std::to_string(c.declared_points.value_or(int(c.points.size()))))
                                   .str(0x3006, 0x0050, "DS", ds_values(xyz)));
        }
        roi_contours.push_back(DataSet()
                                   .str(0x3006, 0x002a, "IS", "255\\0\\0")
                                   .seq(0x3006, 0x0040, contours)
                                   .str(0x3006, 0x0084, "IS", std::to_string(st.number)));
    }
    d.seq(0x3006, 0x0020, rois);
    d.seq(0x3006, 0x0039, roi_contours);
    return d;
}

std::string plastimatch_dicom(const std::string& ct_mha, const std::string& ss_img, const std::string& ss_list,
                              const std::string& dir, const std::string& extra_args, unsigned seed) {
    namespace fs = std::filesystem;
    fs::remove_all(dir);
    const std::string log = dir + ".plastimatch.log";
    const std::string cmd = "plastimatch convert --input '" + ct_mha + "' --input-ss-img '" + ss_img +
                            "' --input-ss-list '" + ss_list + "' --output-dicom '" + dir + "' " + extra_args + " > '" +
                            log + "' 2>&1";
    if (std::system(cmd.c_str()) != 0) throw std::runtime_error("plastimatch failed (see " + log + "): " + cmd);
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    std::vector<int> names(files.size());
    for (std::size_t i = 0; i < names.size(); ++i) names[i] = int(i);
    std::shuffle(names.begin(), names.end(), std::mt19937(seed));
    std::string rtstruct;
    for (std::size_t i = 0; i < files.size(); ++i) {
        const fs::path to = fs::path(dir) / ("f" + std::to_string(names[i]));
        fs::rename(files[i], to);
        if (files[i].filename().string().rfind("rtss", 0) == 0) rtstruct = to.string();
    }
    if (rtstruct.empty()) throw std::runtime_error("plastimatch wrote no rtss file into " + dir);
    return rtstruct;
}

}  // namespace lt::test::dcm
