// The strict XML reader every vendor file goes through.
#include "fuzz_support.h"
#include "io/xml.h"

LT_FUZZ_READER({
    const lt::XmlElement root = lt::parse_xml(std::string(reinterpret_cast<const char*>(data), size), "fuzz.xml");
    for (const lt::XmlElement& c : root.children) {
        try { lt::xml_number(c, "fuzz.xml"); } catch (const lt::InputError&) {}
        try { lt::xml_integer(c, "fuzz.xml"); } catch (const lt::InputError&) {}
        try { lt::xml_bool(c, "fuzz.xml"); } catch (const lt::InputError&) {}
    }
})
