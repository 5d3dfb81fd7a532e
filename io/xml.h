// A small strict XML reader for the vendor scan descriptions (Varian Scan.xml, Elekta
// _Frames.xml, RTK geometry): elements, attributes, character data (entities and CDATA
// resolved), comments, processing instructions and a DOCTYPE without internal subset.
// Anything malformed (mismatched or unclosed tags, unknown entities, duplicate attributes,
// several roots, text outside the root, a DOCTYPE with an internal subset, nesting deeper than
// 256) is an InputError naming the file, the line and the problem. No DTD validation.
#pragma once
#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace lt {

struct XmlElement {
    std::string name;  // as written, namespace prefix included
    std::vector<std::pair<std::string, std::string>> attributes;
    std::string text;  // character data directly inside this element (children's text excluded)
    std::vector<XmlElement> children;
    int line = 0;      // where the start tag is (1-based), for messages

    // The name without its namespace prefix ("a:SAD" -> "SAD").
    std::string_view local_name() const;
    // First child whose local name is `name`, or nullptr.
    const XmlElement* child(std::string_view name) const;
    std::vector<const XmlElement*> children_named(std::string_view name) const;
    const std::string* attribute(std::string_view name) const;
};

// `path` only names the source in messages.
XmlElement parse_xml(const std::string& text, const std::string& path);
// Reads and parses a file; files over max_bytes are refused before reading.
XmlElement read_xml_file(const std::string& path, std::size_t max_bytes = std::size_t(64) << 20);

// Text of an element trimmed of surrounding white space.
std::string xml_trimmed_text(const XmlElement& e);
// The trimmed text as a finite double / integer; InputError(path, "<name>: ...") otherwise.
double xml_number(const XmlElement& e, const std::string& path);
long long xml_integer(const XmlElement& e, const std::string& path);
// "true"/"false" (also "1"/"0", case-insensitive); InputError otherwise.
bool xml_bool(const XmlElement& e, const std::string& path);

}  // namespace lt
