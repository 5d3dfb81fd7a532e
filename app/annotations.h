// The physicist's marks: which projections are tracking misses, each with an optional note.
// Stored as DIR/annotations.json, {"format": "lungtrack-annotations", "version": 1,
// "misses": [{"index": 5, "note": ""}]}, rewritten atomically at every change.
//
// Never lost: a file that exists but cannot be read as annotations (bad JSON, wrong types,
// an index outside the series, a duplicate) is refused with an InputError naming it, and the
// view does not open, so the file is never overwritten by an empty set. The user fixes or
// moves it; nothing is guessed.
#pragma once
#include <cstddef>
#include <map>
#include <string>

namespace lt {

class Annotations {
public:
    // Empty when `path` does not exist. projection_count bounds the indices (0..count-1).
    static Annotations load(const std::string& path, std::size_t projection_count);
    static Annotations parse(const std::string& json_text, const std::string& path_for_errors,
                             std::size_t projection_count);

    bool is_miss(int index) const { return misses_.count(index) != 0; }
    // Marks or unmarks; unmarking drops the note. Returns the new state.
    bool toggle_miss(int index);
    void set_miss(int index, std::string note = {});
    void clear_miss(int index) { misses_.erase(index); }
    // Note of a marked miss (empty when unmarked).
    std::string note(int index) const;
    // Sets the note, marking the projection a miss if it was not (a note explains a miss).
    void set_note(int index, std::string note);
    const std::map<int, std::string>& misses() const { return misses_; }
    std::size_t count() const { return misses_.size(); }

    std::string to_json() const;
    void save(const std::string& path) const;  // atomic (temporary file, then rename)

private:
    std::map<int, std::string> misses_;  // index -> note
};

}  // namespace lt
