#include "app/annotations.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/printable.h"

namespace lt {

namespace {
constexpr std::uintmax_t kMaxFileBytes = 16u << 20;  // far above any real series' marks
constexpr std::size_t kMaxNoteBytes = 4096;
}  // namespace

Annotations Annotations::load(const std::string& path, std::size_t projection_count) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) return {};
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) throw InputError(path, "cannot read its size: " + ec.message());
    if (size > kMaxFileBytes) throw InputError(path, "larger than 16 MiB; not an annotations file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path, "cannot open for reading");
    std::ostringstream ss;
    ss << in.rdbuf();
    return parse(ss.str(), path, projection_count);
}

Annotations Annotations::parse(const std::string& text, const std::string& path, std::size_t projection_count) {
    const std::string keep = " (left untouched: fix or move it away)";
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
        throw InputError(path, std::string("not valid JSON at byte ") + std::to_string(e.byte) + keep);
    }
    if (!j.is_object()) throw InputError(path, "top level is not an object" + keep);
    for (const auto& [key, value] : j.items()) {
        if (key == "format") {
            if (value != "lungtrack-annotations") throw InputError(path, "\"format\" is not \"lungtrack-annotations\"" + keep);
        } else if (key == "version") {
            if (!value.is_number_integer() || value.get<long long>() != 1)
                throw InputError(path, "unsupported \"version\" (expected 1)" + keep);
        } else if (key != "misses") {
            throw InputError(path, "unknown key \"" + excerpt(key) + "\"" + keep);
        }
    }
    if (!j.contains("misses") || !j["misses"].is_array()) throw InputError(path, "\"misses\" must be an array" + keep);
    Annotations a;
    std::size_t n = 0;
    for (const auto& m : j["misses"]) {
        const std::string where = "misses[" + std::to_string(n++) + "]";
        if (!m.is_object()) throw InputError(path, where + " is not an object" + keep);
        for (const auto& [key, value] : m.items())
            if (key != "index" && key != "note") throw InputError(path, where + ": unknown key \"" + excerpt(key) + "\"" + keep);
        if (!m.contains("index") || !m["index"].is_number_integer())
            throw InputError(path, where + ": \"index\" must be an integer" + keep);
        const long long idx = m["index"].get<long long>();
        if (idx < 0 || std::size_t(idx) >= projection_count)
            throw InputError(path, where + ": index " + std::to_string(idx) + " is outside the series (0.." +
                                       std::to_string(projection_count) + ")" + keep);
        std::string note;
        if (m.contains("note")) {
            if (!m["note"].is_string()) throw InputError(path, where + ": \"note\" must be a string" + keep);
            note = m["note"].get<std::string>();
            if (note.size() > kMaxNoteBytes) throw InputError(path, where + ": note longer than 4096 bytes" + keep);
        }
        if (!a.misses_.emplace(int(idx), std::move(note)).second)
            throw InputError(path, where + ": index " + std::to_string(idx) + " is listed twice" + keep);
    }
    return a;
}

bool Annotations::toggle_miss(int index) {
    if (misses_.erase(index)) return false;
    misses_.emplace(index, std::string());
    return true;
}

void Annotations::set_miss(int index, std::string note) { misses_[index] = std::move(note); }

std::string Annotations::note(int index) const {
    auto it = misses_.find(index);
    return it == misses_.end() ? std::string() : it->second;
}

void Annotations::set_note(int index, std::string note) { misses_[index] = std::move(note); }

std::string Annotations::to_json() const {
    nlohmann::json j;
    j["format"] = "lungtrack-annotations";
    j["version"] = 1;
    j["misses"] = nlohmann::json::array();
    for (const auto& [index, note] : misses_) j["misses"].push_back({{"index", index}, {"note", note}});
    return j.dump(2) + "\n";
}

void Annotations::save(const std::string& path) const { write_text_atomically(path, to_json()); }

}  // namespace lt
