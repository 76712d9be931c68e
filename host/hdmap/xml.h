#pragma once
// A small XML DOM over expat, enough for OSM and OpenDRIVE files (a few MB at most): elements with
// attributes, children, text (CDATA included) and the document's comments. Not part of the public API.
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace host::hdmap::xml {

struct Element {
    std::string name;
    std::vector<std::pair<std::string, std::string>> attributes;
    std::vector<Element> children;
    std::string text;  // concatenated character data directly inside this element
    int line = 0;      // where the start tag is, for messages

    // nullptr when absent.
    const std::string* attribute(std::string_view key) const;
    // The first child with this name; nullptr when absent.
    const Element* child(std::string_view child_name) const;
};

struct Document {
    Element root;
    std::vector<std::string> comments;
};

// Throws hdmap::Error "<name_for_messages>:<line>: malformed XML: <expat's reason>" on a syntax error or a
// truncated document.
Document parse(const std::string& text, const std::string& name_for_messages);

// Escapes &, <, >, ' and " for an attribute value.
std::string escape(std::string_view text);

}  // namespace host::hdmap::xml
