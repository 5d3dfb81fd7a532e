// MetaImage reader/writer. Header keys follow ITK's MetaIO spelling; see metaimage.h for
// the accepted keys, synonyms and the TransformMatrix convention.
#include "io/metaimage.h"

#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>

#include "core/huge_pages.h"
#include "core/printable.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "io/ascii.h"

namespace lt {

namespace fs = std::filesystem;

namespace {

constexpr int kMaxDim = 1 << 20;                 // per axis; anything larger is absurd for us
constexpr std::size_t kMaxHeaderBytes = 1 << 16;  // a MetaImage header is a few hundred bytes
constexpr std::size_t kChunkBytes = std::size_t(1) << 20;

std::string trim(const std::string& s) {
    std::size_t b = 0, e = s.size();
    while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
    while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
    return s.substr(b, e - b);
}

std::vector<std::string> split_words(const std::string& s) {
    std::vector<std::string> out;
    std::istringstream in(s);
    std::string w;
    while (in >> w) out.push_back(w);
    return out;
}

std::size_t element_bytes(MetaElementType t) {
    switch (t) {
        case MetaElementType::UChar: case MetaElementType::Char: return 1;
        case MetaElementType::UShort: case MetaElementType::Short: return 2;
        case MetaElementType::UInt: case MetaElementType::Int: case MetaElementType::Float: return 4;
        case MetaElementType::Double: return 8;
    }
    return 1;
}

const char* element_name(MetaElementType t) {
    switch (t) {
        case MetaElementType::UChar: return "MET_UCHAR";
        case MetaElementType::Char: return "MET_CHAR";
        case MetaElementType::UShort: return "MET_USHORT";
        case MetaElementType::Short: return "MET_SHORT";
        case MetaElementType::UInt: return "MET_UINT";
        case MetaElementType::Int: return "MET_INT";
        case MetaElementType::Float: return "MET_FLOAT";
        case MetaElementType::Double: return "MET_DOUBLE";
    }
    return "?";
}

struct Header {
    int ndims = 0;
    std::array<int, 3> size{1, 1, 1};
    glm::dvec3 spacing{1.0};
    glm::dvec3 origin{0.0};
    glm::dmat3 direction{1.0};
    MetaElementType type = MetaElementType::Float;
    bool msb = false;
    bool compressed = false;
    long long compressed_size = -1;  // -1: not given
    long long header_size = 0;       // external data only; -1: data at the end of the file
    bool local = true;
    std::string data_path;           // file holding the voxels
    std::uint64_t data_offset = 0;   // where the voxels start (resolved)
    std::size_t voxel_count = 0;
};

[[noreturn]] void fail(const std::string& file, const std::string& what) { throw InputError(file, what); }

double parse_double(const std::string& file, const std::string& key, const std::string& w) {
    double v = 0.0;
    const char* b = w.data();
    const char* e = w.data() + w.size();
    if (!w.empty() && *b == '+') ++b;
    auto r = std::from_chars(b, e, v);
    if (r.ec != std::errc() || r.ptr != e) fail(file, key + ": bad number '" + excerpt(w) + "'");
    if (!std::isfinite(v)) fail(file, key + ": non-finite number '" + excerpt(w) + "'");
    return v;
}

long long parse_int(const std::string& file, const std::string& key, const std::string& w) {
    long long v = 0;
    const char* b = w.data();
    const char* e = w.data() + w.size();
    if (!w.empty() && *b == '+') ++b;
    auto r = std::from_chars(b, e, v);
    if (r.ec != std::errc() || r.ptr != e) fail(file, key + ": bad integer '" + excerpt(w) + "'");
    return v;
}

std::vector<double> parse_doubles(const std::string& file, const std::string& key, const std::string& value,
                                  std::size_t count) {
    auto words = split_words(value);
    if (words.size() != count)
        fail(file, key + ": expected " + std::to_string(count) + " numbers, got " + std::to_string(words.size()));
    std::vector<double> out;
    for (auto& w : words) out.push_back(parse_double(file, key, w));
    return out;
}

bool parse_bool(const std::string& file, const std::string& key, const std::string& value) {
    std::string v = ascii_lower(value);
    if (v == "true" || v == "1") return true;
    if (v == "false" || v == "0") return false;
    fail(file, key + ": expected True or False, got '" + excerpt(value) + "'");
}

MetaElementType parse_type(const std::string& file, const std::string& value) {
    static const std::map<std::string, MetaElementType> types = {
        {"MET_UCHAR", MetaElementType::UChar},   {"MET_CHAR", MetaElementType::Char},
        {"MET_USHORT", MetaElementType::UShort}, {"MET_SHORT", MetaElementType::Short},
        {"MET_UINT", MetaElementType::UInt},     {"MET_INT", MetaElementType::Int},
        {"MET_FLOAT", MetaElementType::Float},   {"MET_DOUBLE", MetaElementType::Double}};
    auto it = types.find(value);
    if (it == types.end()) fail(file, "unsupported ElementType '" + excerpt(value) + "'");
    return it->second;
}

// Canonical key names (lower case) -> the key we treat them as.
const std::map<std::string, std::string>& key_table() {
    static const std::map<std::string, std::string> t = {
        {"ndims", "NDims"},
        {"dimsize", "DimSize"},
        {"elementspacing", "ElementSpacing"},
        {"offset", "Offset"}, {"origin", "Offset"}, {"position", "Offset"},
        {"transformmatrix", "TransformMatrix"}, {"rotation", "TransformMatrix"}, {"orientation", "TransformMatrix"},
        {"elementtype", "ElementType"},
        {"binarydatabyteordermsb", "ByteOrderMSB"}, {"elementbyteordermsb", "ByteOrderMSB"},
        {"compresseddata", "CompressedData"},
        {"compresseddatasize", "CompressedDataSize"},
        {"elementnumberofchannels", "ElementNumberOfChannels"},
        {"headersize", "HeaderSize"},
        {"objecttype", "ObjectType"},
        {"binarydata", "BinaryData"},
        {"elementdatafile", "ElementDataFile"},
        // Harmless keys real writers (ITK, plastimatch, MeVisLab, 3D Slicer) emit: ignored.
        {"objectsubtype", "-"}, {"name", "-"}, {"id", "-"}, {"parentid", "-"}, {"comment", "-"},
        {"formtypename", "-"}, {"acquisitiondate", "-"}, {"color", "-"}, {"centerofrotation", "-"},
        {"anatomicalorientation", "-"}, {"elementsize", "-"}, {"elementmin", "-"}, {"elementmax", "-"},
        {"modality", "-"}, {"sequenceid", "-"}, {"distanceunits", "-"}, {"elementspacingunits", "-"},
    };
    return t;
}

// ITK writes its metadata dictionary into the header: its own entries (ITK_InputFilterName,
// ITK_original_direction, ...) and, for images converted from DICOM, tags as "gggg|eeee".
bool is_metadata_key(const std::string& key) {
    if (key.rfind("ITK_", 0) == 0) return true;
    if (key.size() != 9 || key[4] != '|') return false;
    for (std::size_t i = 0; i < 9; ++i)
        if (i != 4 && !std::isxdigit(static_cast<unsigned char>(key[i]))) return false;
    return true;
}

Header parse_header(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) fail(path, "cannot open file");
    Header h;
    std::map<std::string, std::string> seen;  // canonical key -> value
    std::string line;
    std::uint64_t consumed = 0;
    bool have_data_file = false;
    std::string data_file;
    while (std::getline(in, line)) {
        consumed += line.size() + 1;
        if (consumed > kMaxHeaderBytes) fail(path, "header too long (no ElementDataFile line?)");
        if (!line.empty() && line.back() == '\r') line.pop_back();
        std::string t = trim(line);
        if (t.empty()) continue;
        auto eq = t.find('=');
        if (eq == std::string::npos) fail(path, "header line without '=': '" + excerpt(t) + "'");
        std::string key = trim(t.substr(0, eq));
        std::string value = trim(t.substr(eq + 1));
        if (is_metadata_key(key)) continue;
        auto it = key_table().find(ascii_lower(key));
        if (it == key_table().end()) fail(path, "unknown header key '" + excerpt(key) + "'");
        const std::string& canon = it->second;
        if (canon == "-") continue;
        if (seen.count(canon)) fail(path, "header key '" + excerpt(key) + "' given twice (or with a synonym)");
        seen[canon] = value;
        if (canon == "ElementDataFile") {
            if (in.eof()) --consumed;  // last line had no newline: there are no data bytes
            have_data_file = true;
            data_file = value;
            break;  // everything after this line is voxel data (LOCAL) or ignored
        }
    }
    if (!have_data_file) fail(path, "no ElementDataFile line (not a MetaImage header, or truncated)");

    auto need = [&](const std::string& k) -> const std::string& {
        auto f = seen.find(k);
        if (f == seen.end()) fail(path, "missing header key " + k);
        return f->second;
    };
    auto has = [&](const std::string& k) { return seen.count(k) != 0; };

    if (has("ObjectType") && ascii_lower(seen["ObjectType"]) != "image")
        fail(path, "ObjectType is '" + excerpt(seen["ObjectType"]) + "', expected Image");
    if (has("BinaryData") && !parse_bool(path, "BinaryData", seen["BinaryData"]))
        fail(path, "BinaryData = False (ASCII voxel data) is not supported");
    if (has("ElementNumberOfChannels")) {
        long long c = parse_int(path, "ElementNumberOfChannels", seen["ElementNumberOfChannels"]);
        if (c != 1) fail(path, "ElementNumberOfChannels = " + std::to_string(c) + ", only 1 is supported");
    }

    long long nd = parse_int(path, "NDims", need("NDims"));
    if (nd != 2 && nd != 3) fail(path, "NDims = " + std::to_string(nd) + ", only 2 or 3 are supported");
    h.ndims = int(nd);
    const std::size_t n = std::size_t(nd);

    auto dims = split_words(need("DimSize"));
    if (dims.size() != n) fail(path, "DimSize: expected " + std::to_string(n) + " integers");
    for (std::size_t a = 0; a < n; ++a) {
        long long d = parse_int(path, "DimSize", dims[a]);
        if (d <= 0) fail(path, "DimSize: dimension " + std::to_string(d) + " must be positive");
        if (d > kMaxDim) fail(path, "DimSize: dimension " + std::to_string(d) + " is absurd");
        h.size[a] = int(d);
    }
    if (has("ElementSpacing")) {
        auto s = parse_doubles(path, "ElementSpacing", seen["ElementSpacing"], n);
        for (std::size_t a = 0; a < n; ++a) {
            if (!(s[a] > 0.0)) fail(path, "ElementSpacing must be positive");
            h.spacing[int(a)] = s[a];
        }
    }
    if (has("Offset")) {
        auto o = parse_doubles(path, "Offset", seen["Offset"], n);
        for (std::size_t a = 0; a < n; ++a) h.origin[int(a)] = o[a];
    }
    if (has("TransformMatrix")) {
        // ITK MetaImageIO: numbers n*a .. n*a+n-1 are the direction of axis a (GridGeometry's column a).
        auto m = parse_doubles(path, "TransformMatrix", seen["TransformMatrix"], n * n);
        for (std::size_t a = 0; a < n; ++a)
            for (std::size_t c = 0; c < n; ++c) h.direction[int(a)][int(c)] = m[a * n + c];
        // GridGeometry::world_to_index inverts by transposing: the axes must be orthonormal.
        const glm::dmat3 dtd = glm::transpose(h.direction) * h.direction;
        double worst = 0.0;
        for (int a = 0; a < 3; ++a)
            for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(dtd[a][c] - (a == c ? 1.0 : 0.0)));
        if (!(worst < 1e-4)) fail(path, "TransformMatrix is not a rotation (axes not orthonormal)");
    }
    h.type = parse_type(path, need("ElementType"));
    if (has("ByteOrderMSB")) h.msb = parse_bool(path, "BinaryDataByteOrderMSB", seen["ByteOrderMSB"]);
    if (has("CompressedData")) h.compressed = parse_bool(path, "CompressedData", seen["CompressedData"]);
    if (has("CompressedDataSize")) {
        h.compressed_size = parse_int(path, "CompressedDataSize", seen["CompressedDataSize"]);
        if (h.compressed_size <= 0) fail(path, "CompressedDataSize must be positive");
    }
    if (has("HeaderSize")) {
        h.header_size = parse_int(path, "HeaderSize", seen["HeaderSize"]);
        if (h.header_size < -1) fail(path, "HeaderSize must be >= 0 (or -1)");
    }
    h.voxel_count = std::size_t(h.size[0]) * std::size_t(h.size[1]) * std::size_t(h.size[2]);  // < 2^60

    if (ascii_lower(data_file) == "local") {
        h.local = true;
        h.data_path = path;
        h.data_offset = consumed;
        if (has("HeaderSize")) fail(path, "HeaderSize is only meaningful with an external ElementDataFile");
    } else {
        if (data_file.empty()) fail(path, "ElementDataFile is empty");
        std::string low = ascii_lower(data_file);
        if (low == "list" || data_file.find('%') != std::string::npos || split_words(data_file).size() != 1)
            fail(path, "ElementDataFile '" + excerpt(data_file) + "': file lists and patterns are not supported");
        h.local = false;
        h.data_path = (fs::path(path).parent_path() / data_file).string();
    }
    return h;
}

void check_memory(const std::string& path, const Header& h, std::size_t voxels, const MetaReadOptions& opts) {
    // voxels < 2^60 (each axis <= 2^20), so voxels * 4 cannot overflow 64 bits.
    const std::size_t bytes = voxels * sizeof(float);
    if (bytes > opts.memory_cap_bytes)
        fail(path, "image of " + std::to_string(h.size[0]) + "x" + std::to_string(h.size[1]) + "x" +
                       std::to_string(h.size[2]) + " would need " + std::to_string(bytes >> 20) +
                       " MiB, over the memory cap of " + std::to_string(opts.memory_cap_bytes >> 20) + " MiB");
}

template <class T>
T load_elem(const unsigned char* p, bool swap) {
    T v;
    if (!swap) {
        std::memcpy(&v, p, sizeof(T));
    } else {
        unsigned char b[sizeof(T)];
        for (std::size_t i = 0; i < sizeof(T); ++i) b[i] = p[sizeof(T) - 1 - i];
        std::memcpy(&v, b, sizeof(T));
    }
    return v;
}

// Converts `count` stored elements to float; returns the index of the first non-finite, or -1.
long long decode(const unsigned char* src, std::size_t count, MetaElementType t, bool msb, float* dst) {
    const bool swap = msb != (std::endian::native == std::endian::big);
    const std::size_t eb = element_bytes(t);
    long long bad = -1;
    for (std::size_t i = 0; i < count; ++i) {
        const unsigned char* p = src + i * eb;
        float f = 0.0f;
        switch (t) {
            case MetaElementType::UChar: f = float(p[0]); break;
            case MetaElementType::Char: f = float(static_cast<signed char>(p[0])); break;
            case MetaElementType::UShort: f = float(load_elem<std::uint16_t>(p, swap)); break;
            case MetaElementType::Short: f = float(load_elem<std::int16_t>(p, swap)); break;
            case MetaElementType::UInt: f = float(load_elem<std::uint32_t>(p, swap)); break;
            case MetaElementType::Int: f = float(load_elem<std::int32_t>(p, swap)); break;
            case MetaElementType::Float: f = load_elem<float>(p, swap); break;
            case MetaElementType::Double: f = float(load_elem<double>(p, swap)); break;
        }
        if (bad < 0 && !std::isfinite(f)) bad = (long long)i;
        dst[i] = f;
    }
    return bad;
}

// Takes decoded elements in order: sink(i, values, n) gets elements first + i .. first + i + n - 1.
using ElementSink = std::function<void(std::size_t, const float*, std::size_t)>;

// Reads stored elements [first, first + count) of the image, decoded to float, into `sink`
// a chunk at a time (a label goes to bytes without a float copy of the whole volume).
void read_elements(const std::string& path, const Header& h, std::size_t first, std::size_t count, const ElementSink& sink,
                   const MetaReadOptions& opts) {
    const std::size_t eb = element_bytes(h.type);
    const std::uint64_t total_bytes = std::uint64_t(h.voxel_count) * eb;
    std::ifstream in(h.data_path, std::ios::binary);
    if (!in) fail(h.data_path, "cannot open voxel data file (ElementDataFile of " + path + ")");
    std::error_code ec;
    const std::uint64_t file_size = fs::file_size(h.data_path, ec);
    if (ec) fail(h.data_path, "cannot get the size of the voxel data file");

    std::uint64_t offset = h.data_offset;
    if (!h.local) offset = h.header_size >= 0 ? std::uint64_t(h.header_size) : 0;
    if (offset > file_size) fail(h.data_path, "HeaderSize is larger than the file");
    const std::uint64_t available = file_size - offset;

    std::vector<float> values;
    // Decodes n stored elements at src, element first + at onwards, and hands them on.
    auto emit = [&](const unsigned char* src, std::size_t n, std::size_t at) {
        values.resize(n);
        const long long bad = decode(src, n, h.type, h.msb, values.data());
        if (bad >= 0 && !opts.allow_non_finite)
            fail(path, "non-finite voxel value (NaN or Inf) at element " + std::to_string(first + at + std::size_t(bad)));
        sink(at, values.data(), n);
    };

    std::vector<unsigned char> buf;
    if (!h.compressed) {
        if (!h.local && h.header_size == -1) {
            if (available < total_bytes) fail(h.data_path, "truncated: voxel data shorter than DimSize needs");
            offset = file_size - total_bytes;
        } else if (available < total_bytes) {
            fail(h.data_path, "truncated: " + std::to_string(available) + " bytes of voxel data, DimSize and ElementType need " +
                                  std::to_string(total_bytes));
        } else if (available > total_bytes) {
            fail(h.data_path, "data size mismatch: " + std::to_string(available) + " bytes of voxel data, DimSize and ElementType need " +
                                  std::to_string(total_bytes));
        }
        in.seekg(std::streamoff(offset + std::uint64_t(first) * eb));
        std::size_t done = 0;
        while (done < count) {
            std::size_t n = std::min(count - done, kChunkBytes / eb);
            buf.resize(n * eb);
            in.read(reinterpret_cast<char*>(buf.data()), std::streamsize(n * eb));
            if (in.gcount() != std::streamsize(n * eb)) fail(h.data_path, "read error in voxel data");
            emit(buf.data(), n, done);
            done += n;
        }
        return;
    }

    // zlib stream: inflate incrementally, keep only elements [first, first + count).
    std::uint64_t comp_left = available;
    if (h.compressed_size > 0) {
        if (std::uint64_t(h.compressed_size) > available)
            fail(h.data_path, "truncated: CompressedDataSize is " + std::to_string(h.compressed_size) + " bytes, file holds " +
                                  std::to_string(available));
        comp_left = std::uint64_t(h.compressed_size);
    }
    in.seekg(std::streamoff(offset));
    z_stream zs{};
    if (inflateInit(&zs) != Z_OK) fail(path, "zlib initialisation failed");
    struct Guard { z_stream* z; ~Guard() { inflateEnd(z); } } guard{&zs};

    std::vector<unsigned char> inbuf(std::size_t(1) << 18);
    std::vector<unsigned char> outbuf(kChunkBytes - kChunkBytes % eb);
    std::uint64_t produced = 0;                 // bytes of decompressed stream so far
    const std::uint64_t want_begin = std::uint64_t(first) * eb;
    const std::uint64_t want_end = want_begin + std::uint64_t(count) * eb;
    std::vector<unsigned char> pending;  // partial element carried over a chunk boundary
    bool ended = false;
    while (!ended) {
        if (zs.avail_in == 0) {
            if (comp_left == 0) fail(h.data_path, "truncated compressed voxel data (zlib stream not finished)");
            std::size_t n = std::size_t(std::min<std::uint64_t>(comp_left, inbuf.size()));
            in.read(reinterpret_cast<char*>(inbuf.data()), std::streamsize(n));
            if (in.gcount() != std::streamsize(n)) fail(h.data_path, "read error in compressed voxel data");
            comp_left -= n;
            zs.next_in = inbuf.data();
            zs.avail_in = uInt(n);
        }
        zs.next_out = outbuf.data();
        zs.avail_out = uInt(outbuf.size());
        int rc = inflate(&zs, Z_NO_FLUSH);
        if (rc == Z_STREAM_END) ended = true;
        else if (rc == Z_BUF_ERROR && zs.avail_in == 0) continue;  // needs more input
        else if (rc != Z_OK)
            fail(h.data_path, std::string("zlib error in compressed voxel data: ") + (zs.msg ? zs.msg : std::to_string(rc)));
        const std::size_t got = outbuf.size() - zs.avail_out;
        if (produced + got > total_bytes)
            fail(h.data_path, "data size mismatch: compressed data inflates to more than DimSize and ElementType need (" +
                                  std::to_string(total_bytes) + " bytes)");
        // Copy the overlap of [produced, produced + got) with the wanted byte range.
        std::uint64_t lo = std::max(produced, want_begin), hi = std::min(produced + got, want_end);
        for (std::uint64_t b = lo; b < hi;) {
            // Gather whole elements; element boundaries may not align with chunk boundaries.
            const std::uint64_t elem = (b - want_begin) / eb;
            const std::uint64_t elem_start = want_begin + elem * eb;
            std::size_t have = std::size_t(b - elem_start);
            std::size_t take = std::size_t(std::min<std::uint64_t>(hi - b, eb - have));
            if (have == 0 && take == eb && hi - b >= eb) {
                std::size_t whole = std::size_t((hi - b) / eb);
                emit(outbuf.data() + (b - produced), whole, std::size_t(elem));
                b += whole * eb;
                continue;
            }
            if (have == 0) pending.clear();
            pending.insert(pending.end(), outbuf.data() + (b - produced), outbuf.data() + (b - produced) + take);
            b += take;
            if (pending.size() == eb) {
                emit(pending.data(), 1, std::size_t(elem));
                pending.clear();
            }
        }
        produced += got;
        if (!ended && produced >= want_end && produced < total_bytes && count != h.voxel_count) {
            return;  // slice read: the rest of the stream is not needed
        }
    }
    if (produced < total_bytes)
        fail(h.data_path, "data size mismatch: compressed data inflates to " + std::to_string(produced) +
                              " bytes, DimSize and ElementType need " + std::to_string(total_bytes));
    if (zs.avail_in != 0 || comp_left != 0)
        fail(h.data_path, "data size mismatch: bytes after the end of the compressed voxel data");
}

GridGeometry grid_of(const Header& h) {
    GridGeometry g;
    g.size = h.size;
    g.origin_mm = h.origin;
    g.spacing_mm = h.spacing;
    g.direction = h.direction;
    return g;
}

void write_header(std::ostream& out, const GridGeometry& g, MetaElementType t, bool compress, std::size_t comp_size,
                  const std::string& data_file) {
    char buf[256];
    out << "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n";
    out << "CompressedData = " << (compress ? "True" : "False") << "\n";
    if (compress) out << "CompressedDataSize = " << comp_size << "\n";
    out << "TransformMatrix =";
    for (int a = 0; a < 3; ++a)
        for (int c = 0; c < 3; ++c) {
            std::snprintf(buf, sizeof buf, " %.17g", g.direction[a][c]);
            out << buf;
        }
    std::snprintf(buf, sizeof buf, "\nOffset = %.17g %.17g %.17g\n", g.origin_mm.x, g.origin_mm.y, g.origin_mm.z);
    out << buf;
    std::snprintf(buf, sizeof buf, "ElementSpacing = %.17g %.17g %.17g\n", g.spacing_mm.x, g.spacing_mm.y, g.spacing_mm.z);
    out << buf;
    out << "DimSize = " << g.size[0] << " " << g.size[1] << " " << g.size[2] << "\n";
    out << "ElementType = " << element_name(t) << "\n";
    out << "ElementDataFile = " << data_file << "\n";
}

std::vector<unsigned char> maybe_compress(std::vector<unsigned char> raw, bool compress) {
    if (!compress) return raw;
    uLongf n = compressBound(uLong(raw.size()));
    std::vector<unsigned char> out(n);
    if (compress2(out.data(), &n, raw.data(), uLong(raw.size()), Z_BEST_SPEED) != Z_OK)
        throw std::runtime_error("zlib compression failed");
    out.resize(n);
    return out;
}

// `path`: the file the temporary `tmp` becomes (what an OutputError names).
void write_bytes_file(const std::string& path, const std::string& tmp, const std::string* header,
                      const std::vector<unsigned char>& data) {
    errno = 0;
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw OutputError(path, "cannot open for writing (" + last_system_error() + ")");
    if (header) out << *header;
    out.write(reinterpret_cast<const char*>(data.data()), std::streamsize(data.size()));
    out.flush();
    if (!out) throw OutputError(path, "write failed (" + last_system_error() + ")");
}

void write_any(const std::string& path, const GridGeometry& g, MetaElementType t, std::vector<unsigned char> raw,
               bool compress) {
    const std::string ext = ascii_lower(fs::path(path).extension().string());
    if (ext != ".mha" && ext != ".mhd") throw std::invalid_argument(path + ": MetaImage name must end in .mha or .mhd");
    std::vector<unsigned char> data = maybe_compress(std::move(raw), compress);
    if (ext == ".mha") {
        std::ostringstream hdr;
        write_header(hdr, g, t, compress, data.size(), "LOCAL");
        const std::string h = hdr.str();
        write_atomically(path, [&](const std::string& tmp) { write_bytes_file(path, tmp, &h, data); });
    } else {
        const std::string data_name = fs::path(path).stem().string() + (compress ? ".zraw" : ".raw");
        const std::string data_path = (fs::path(path).parent_path() / data_name).string();
        std::ostringstream hdr;
        write_header(hdr, g, t, compress, data.size(), data_name);
        const std::string h = hdr.str();
        // Both files complete under temporary names before either replaces anything.
        const std::string tmp_data = temporary_path_for(data_path), tmp_hdr = temporary_path_for(path);
        try {
            write_bytes_file(data_path, tmp_data, nullptr, data);
            std::vector<unsigned char> hb(h.begin(), h.end());
            write_bytes_file(path, tmp_hdr, nullptr, hb);
            std::error_code ec;
            fs::rename(tmp_data, data_path, ec);
            if (ec) throw OutputError(data_path, "cannot put the file in place (" + ec.message() + ")");
            fs::rename(tmp_hdr, path, ec);
            if (ec) throw OutputError(path, "cannot put the file in place (" + ec.message() + ")");
        } catch (...) {
            std::error_code ec;
            fs::remove(tmp_data, ec);
            fs::remove(tmp_hdr, ec);
            throw;
        }
    }
}

template <class T>
void store(std::vector<unsigned char>& raw, std::size_t i, double v) {
    T x;
    if constexpr (std::is_integral_v<T>) {
        double r = std::nearbyint(v);
        r = std::clamp(r, double(std::numeric_limits<T>::min()), double(std::numeric_limits<T>::max()));
        x = T(r);
    } else {
        x = T(v);
    }
    std::memcpy(raw.data() + i * sizeof(T), &x, sizeof(T));  // little-endian host (checked below)
}

// The same into dst, as float.
void read_elements(const std::string& path, const Header& h, std::size_t first, std::size_t count, float* dst,
                   const MetaReadOptions& opts) {
    read_elements(path, h, first, count,
                  [dst](std::size_t at, const float* v, std::size_t n) { std::copy(v, v + n, dst + at); }, opts);
}

}  // namespace

MetaImage read_metaimage(const std::string& path, const MetaReadOptions& opts) {
    Header h = parse_header(path);
    check_memory(path, h, h.voxel_count, opts);
    MetaImage m;
    m.ndims = h.ndims;
    m.element_type = h.type;
    m.grid = grid_of(h);
    reserve_huge(m.data, h.voxel_count);
    m.data.resize(h.voxel_count);
    read_elements(path, h, 0, h.voxel_count, m.data.data(), opts);
    return m;
}

MetaImage read_metaimage_header(const std::string& path) {
    const Header h = parse_header(path);
    MetaImage m;
    m.ndims = h.ndims;
    m.element_type = h.type;
    m.grid = grid_of(h);
    return m;
}

MetaImage read_metaimage_slice(const std::string& path, int index, const MetaReadOptions& opts) {
    Header h = parse_header(path);
    MetaImage m;
    m.element_type = h.type;
    m.grid = grid_of(h);
    if (index < 0) {
        if (h.ndims != 2 && h.size[2] != 1)
            fail(path, "is a 3D stack of " + std::to_string(h.size[2]) + " slices: an index_in_file is needed");
        check_memory(path, h, h.voxel_count, opts);
        m.ndims = 2;  // a 2D image, or a 3D file holding one slice
        m.data.resize(h.voxel_count);
        read_elements(path, h, 0, h.voxel_count, m.data.data(), opts);
        return m;
    }
    if (h.ndims != 3 && index != 0) fail(path, "is a 2D image: index_in_file " + std::to_string(index) + " does not exist");
    if (index >= h.size[2])
        fail(path, "index_in_file " + std::to_string(index) + " is out of range (stack of " + std::to_string(h.size[2]) +
                       " slices)");
    const std::size_t slice = std::size_t(h.size[0]) * std::size_t(h.size[1]);
    check_memory(path, h, slice, opts);
    m.ndims = 2;
    m.grid.size[2] = 1;
    m.grid.origin_mm = h.origin + h.direction * glm::dvec3(0.0, 0.0, h.spacing.z * index);
    m.data.resize(slice);
    read_elements(path, h, slice * std::size_t(index), slice, m.data.data(), opts);
    return m;
}

VolumeF read_ct_hu(const std::string& path, const MetaReadOptions& opts) {
    MetaImage m = read_metaimage(path, opts);
    if (m.ndims != 3) fail(path, "CT must be a 3D image (NDims = 3)");
    VolumeF v;
    v.grid = m.grid;
    v.voxels = std::move(m.data);
    return v;
}

VolumeU8 read_label(const std::string& path, const GridGeometry& ct_grid, const MetaReadOptions& opts) {
    const Header h = parse_header(path);
    check_memory(path, h, h.voxel_count, opts);
    const GridGeometry grid = grid_of(h);
    if (h.ndims != 3) fail(path, "label must be a 3D image (NDims = 3)");
    if (!grid.same_grid(ct_grid)) {
        auto desc = [](const GridGeometry& g) {
            char b[256];
            std::snprintf(b, sizeof b, "%dx%dx%d, origin (%g, %g, %g) mm, spacing (%g, %g, %g) mm", g.size[0], g.size[1],
                          g.size[2], g.origin_mm.x, g.origin_mm.y, g.origin_mm.z, g.spacing_mm.x, g.spacing_mm.y,
                          g.spacing_mm.z);
            return std::string(b);
        };
        fail(path, "label grid (" + desc(grid) + ") differs from CT grid (" + desc(ct_grid) + ")");
    }
    VolumeU8 v;
    v.grid = grid;
    reserve_huge(v.voxels, h.voxel_count);
    v.voxels.resize(h.voxel_count);
    std::uint8_t* out = v.voxels.data();
    read_elements(path, h, 0, h.voxel_count, [&](std::size_t at, const float* x, std::size_t n) {
        for (std::size_t i = 0; i < n; ++i) {
            if (!(x[i] >= 0.0f && x[i] <= 255.0f && x[i] == float(int(x[i]))))  // int(x): floor here, no libm call per voxel
                fail(path, "label value " + std::to_string(x[i]) + " at voxel " + std::to_string(at + i) +
                               " is not an integer in 0..255");
            out[at + i] = std::uint8_t(x[i]);
        }
    }, opts);
    return v;
}

void write_metaimage(const std::string& path, const VolumeF& vol, MetaElementType stored_as, bool compress) {
    static_assert(std::endian::native == std::endian::little, "writer assumes a little-endian host");
    const std::size_t n = vol.voxels.size();
    if (n != vol.grid.voxel_count()) throw std::invalid_argument(path + ": volume size does not match its grid");
    std::vector<unsigned char> raw(n * element_bytes(stored_as));
    for (std::size_t i = 0; i < n; ++i) {
        const float v = vol.voxels[i];
        if (std::isnan(v) && stored_as != MetaElementType::Float && stored_as != MetaElementType::Double)
            throw std::invalid_argument(path + ": NaN voxel cannot be stored as " + element_name(stored_as));
        switch (stored_as) {
            case MetaElementType::UChar: store<std::uint8_t>(raw, i, v); break;
            case MetaElementType::Char: store<std::int8_t>(raw, i, v); break;
            case MetaElementType::UShort: store<std::uint16_t>(raw, i, v); break;
            case MetaElementType::Short: store<std::int16_t>(raw, i, v); break;
            case MetaElementType::UInt: store<std::uint32_t>(raw, i, v); break;
            case MetaElementType::Int: store<std::int32_t>(raw, i, v); break;
            case MetaElementType::Float: store<float>(raw, i, v); break;
            case MetaElementType::Double: store<double>(raw, i, v); break;
        }
    }
    write_any(path, vol.grid, stored_as, std::move(raw), compress);
}

void write_metaimage(const std::string& path, const VolumeU8& vol, bool compress) {
    if (vol.voxels.size() != vol.grid.voxel_count()) throw std::invalid_argument(path + ": volume size does not match its grid");
    std::vector<unsigned char> raw(vol.voxels.begin(), vol.voxels.end());
    write_any(path, vol.grid, MetaElementType::UChar, std::move(raw), compress);
}

}  // namespace lt
