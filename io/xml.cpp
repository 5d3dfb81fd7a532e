#include "io/xml.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/ascii.h"
#include "core/errors.h"
#include "core/printable.h"

namespace lt {

namespace {

constexpr int kMaxDepth = 256;

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
bool is_name_start(char c) {
    return std::isalpha(static_cast<unsigned char>(c)) || c == '_' || c == ':' || static_cast<unsigned char>(c) >= 0x80;
}
bool is_name_char(char c) {
    return is_name_start(c) || std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '.';
}

void append_utf8(std::string& out, unsigned long cp) {
    if (cp < 0x80) {
        out += char(cp);
    } else if (cp < 0x800) {
        out += char(0xC0 | (cp >> 6));
        out += char(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
        out += char(0xE0 | (cp >> 12));
        out += char(0x80 | ((cp >> 6) & 0x3F));
        out += char(0x80 | (cp & 0x3F));
    } else {
        out += char(0xF0 | (cp >> 18));
        out += char(0x80 | ((cp >> 12) & 0x3F));
        out += char(0x80 | ((cp >> 6) & 0x3F));
        out += char(0x80 | (cp & 0x3F));
    }
}

class Parser {
public:
    Parser(const std::string& text, const std::string& path) : s_(text), path_(path) {}

    XmlElement document() {
        if (s_.size() >= 3 && s_.compare(0, 3, "\xEF\xBB\xBF") == 0) pos_ = 3;  // UTF-8 byte order mark
        bool have_root = false, have_doctype = false;
        XmlElement root;
        while (true) {
            skip_space();
            if (pos_ >= s_.size()) break;
            if (starts("<?")) {
                skip_pi();
            } else if (starts("<!--")) {
                skip_comment();
            } else if (starts("<!DOCTYPE")) {
                if (have_root || have_doctype) fail("DOCTYPE after the root element or twice");
                skip_doctype();
                have_doctype = true;
            } else if (starts("<")) {
                if (have_root) fail("a second root element");
                root = element(0);
                have_root = true;
            } else {
                fail("text outside the root element");
            }
        }
        if (!have_root) fail("no root element");
        return root;
    }

private:
    const std::string& s_;
    const std::string& path_;
    std::size_t pos_ = 0;

    [[noreturn]] void fail(const std::string& what) const {
        throw InputError(path_, "malformed XML at line " + std::to_string(line_at(pos_)) + ": " + what);
    }
    int line_at(std::size_t p) const {
        int line = 1;
        for (std::size_t i = 0; i < p && i < s_.size(); ++i)
            if (s_[i] == '\n') ++line;
        return line;
    }
    bool starts(const char* lit) const { return s_.compare(pos_, std::char_traits<char>::length(lit), lit) == 0; }
    void skip_space() {
        while (pos_ < s_.size() && is_space(s_[pos_])) ++pos_;
    }
    void expect(char c) {
        if (pos_ >= s_.size() || s_[pos_] != c) fail(std::string("expected '") + c + "'");
        ++pos_;
    }
    std::size_t find_or_fail(const char* lit, const char* what) {
        const std::size_t e = s_.find(lit, pos_);
        if (e == std::string::npos) fail(std::string("unterminated ") + what);
        return e;
    }
    void skip_pi() {
        pos_ = find_or_fail("?>", "processing instruction") + 2;
    }
    void skip_comment() {
        pos_ += 4;
        const std::size_t e = find_or_fail("--", "comment");
        if (s_.compare(e, 3, "-->") != 0) {
            pos_ = e;
            fail("'--' inside a comment");
        }
        pos_ = e + 3;
    }
    void skip_doctype() {
        pos_ += 9;
        while (pos_ < s_.size() && s_[pos_] != '>') {
            if (s_[pos_] == '[') fail("a DOCTYPE internal subset is not supported");
            if (s_[pos_] == '"' || s_[pos_] == '\'') {
                const char q = s_[pos_++];
                const std::size_t e = s_.find(q, pos_);
                if (e == std::string::npos) fail("unterminated DOCTYPE");
                pos_ = e;
            }
            ++pos_;
        }
        if (pos_ >= s_.size()) fail("unterminated DOCTYPE");
        ++pos_;
    }
    std::string name() {
        if (pos_ >= s_.size() || !is_name_start(s_[pos_])) fail("expected a name");
        const std::size_t b = pos_;
        while (pos_ < s_.size() && is_name_char(s_[pos_])) ++pos_;
        return s_.substr(b, pos_ - b);
    }
    // Resolves one entity at pos_ ('&'), appending its character(s).
    void entity(std::string& out) {
        const std::size_t semi = s_.find(';', pos_);
        if (semi == std::string::npos || semi - pos_ > 12) fail("'&' that starts no entity");
        const std::string ent = s_.substr(pos_ + 1, semi - pos_ - 1);
        if (ent == "lt") out += '<';
        else if (ent == "gt") out += '>';
        else if (ent == "amp") out += '&';
        else if (ent == "quot") out += '"';
        else if (ent == "apos") out += '\'';
        else if (ent.size() >= 2 && ent[0] == '#') {
            const bool hex = ent[1] == 'x';
            const std::string digits = ent.substr(hex ? 2 : 1);
            unsigned long cp = 0;
            const auto r = std::from_chars(digits.data(), digits.data() + digits.size(), cp, hex ? 16 : 10);
            if (digits.empty() || r.ec != std::errc() || r.ptr != digits.data() + digits.size() || cp == 0 ||
                cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF))
                fail("bad character reference '&" + ent + ";'");
            append_utf8(out, cp);
        } else {
            fail("unknown entity '&" + ent + ";'");
        }
        pos_ = semi + 1;
    }
    XmlElement element(int depth) {
        if (depth >= kMaxDepth) fail("elements nested deeper than " + std::to_string(kMaxDepth));
        XmlElement e;
        e.line = line_at(pos_);
        expect('<');
        e.name = name();
        while (true) {
            const bool had_space = pos_ < s_.size() && is_space(s_[pos_]);
            skip_space();
            if (pos_ >= s_.size()) fail("unterminated start tag <" + excerpt(e.name) + ">");
            if (s_[pos_] == '/') {
                ++pos_;
                expect('>');
                return e;
            }
            if (s_[pos_] == '>') {
                ++pos_;
                break;
            }
            if (!had_space) fail("attributes of <" + excerpt(e.name) + "> must be separated by white space");
            std::string an = name();
            skip_space();
            expect('=');
            skip_space();
            if (pos_ >= s_.size() || (s_[pos_] != '"' && s_[pos_] != '\'')) fail("attribute value must be quoted");
            const char q = s_[pos_++];
            std::string value;
            while (true) {
                if (pos_ >= s_.size()) fail("unterminated attribute value");
                const char c = s_[pos_];
                if (c == q) break;
                if (c == '<') fail("'<' in an attribute value");
                if (c == '&') entity(value);
                else {
                    value += c;
                    ++pos_;
                }
            }
            ++pos_;
            for (const auto& a : e.attributes)
                if (a.first == an) fail("duplicate attribute '" + excerpt(an) + "' on <" + excerpt(e.name) + ">");
            e.attributes.emplace_back(std::move(an), std::move(value));
        }
        // Content.
        while (true) {
            if (pos_ >= s_.size()) fail("<" + excerpt(e.name) + "> (line " + std::to_string(e.line) + ") is never closed");
            const char c = s_[pos_];
            if (c == '<') {
                if (starts("</")) {
                    pos_ += 2;
                    const std::string closing = name();
                    skip_space();
                    expect('>');
                    if (closing != e.name)
                        fail("</" + excerpt(closing) + "> closes <" + excerpt(e.name) + "> (line " + std::to_string(e.line) + ")");
                    return e;
                }
                if (starts("<!--")) skip_comment();
                else if (starts("<![CDATA[")) {
                    pos_ += 9;
                    const std::size_t end = find_or_fail("]]>", "CDATA section");
                    e.text.append(s_, pos_, end - pos_);
                    pos_ = end + 3;
                } else if (starts("<?")) skip_pi();
                else if (starts("<!")) fail("unexpected markup declaration inside <" + excerpt(e.name) + ">");
                else e.children.push_back(element(depth + 1));
            } else if (c == '&') {
                entity(e.text);
            } else {
                e.text += c;
                ++pos_;
            }
        }
    }
};

}  // namespace

std::string_view XmlElement::local_name() const {
    const std::size_t colon = name.find(':');
    return colon == std::string::npos ? std::string_view(name) : std::string_view(name).substr(colon + 1);
}

const XmlElement* XmlElement::child(std::string_view n) const {
    for (const auto& c : children)
        if (c.local_name() == n) return &c;
    return nullptr;
}

std::vector<const XmlElement*> XmlElement::children_named(std::string_view n) const {
    std::vector<const XmlElement*> out;
    for (const auto& c : children)
        if (c.local_name() == n) out.push_back(&c);
    return out;
}

const std::string* XmlElement::attribute(std::string_view n) const {
    for (const auto& a : attributes)
        if (a.first == n) return &a.second;
    return nullptr;
}

XmlElement parse_xml(const std::string& text, const std::string& path) { return Parser(text, path).document(); }

XmlElement read_xml_file(const std::string& path, std::size_t max_bytes) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, "cannot open file (missing or not a regular file)");
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) throw InputError(path, "cannot read its size");
    if (size > max_bytes) throw InputError(path, "XML file of " + std::to_string(size) + " bytes is over the limit of " +
                                                     std::to_string(max_bytes));
    std::ifstream f(path, std::ios::binary);
    std::ostringstream ss;
    ss << f.rdbuf();
    if (!f && !f.eof()) throw InputError(path, "read failed");
    return parse_xml(ss.str(), path);
}

std::string xml_trimmed_text(const XmlElement& e) {
    std::size_t b = 0, n = e.text.size();
    while (b < n && is_space(e.text[b])) ++b;
    while (n > b && is_space(e.text[n - 1])) --n;
    return e.text.substr(b, n - b);
}

double xml_number(const XmlElement& e, const std::string& path) {
    const std::string t = xml_trimmed_text(e);
    double v = 0.0;
    const char* b = t.data();
    const char* end = t.data() + t.size();
    if (!t.empty() && *b == '+') ++b;  // from_chars refuses a leading '+'
    const auto r = std::from_chars(b, end, v);
    if (t.empty() || r.ec != std::errc() || r.ptr != end || !std::isfinite(v))
        throw InputError(path, "<" + excerpt(e.name) + "> (line " + std::to_string(e.line) + ") is not a finite number: '" +
                                   excerpt(t) + "'");
    return v;
}

long long xml_integer(const XmlElement& e, const std::string& path) {
    const std::string t = xml_trimmed_text(e);
    long long v = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size())
        throw InputError(path, "<" + excerpt(e.name) + "> (line " + std::to_string(e.line) + ") is not an integer: '" +
                                   excerpt(t) + "'");
    return v;
}

bool xml_bool(const XmlElement& e, const std::string& path) {
    const std::string t = ascii_lower(xml_trimmed_text(e));
    if (t == "true" || t == "1") return true;
    if (t == "false" || t == "0") return false;
    throw InputError(path, "<" + excerpt(e.name) + "> (line " + std::to_string(e.line) + ") is not true or false: '" +
                               excerpt(t) + "'");
}

}  // namespace lt
