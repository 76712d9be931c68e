#pragma once
// A parser of the protobuf text format (what Apollo's base_map.txt is), without a protobuf dependency and
// without a schema: every field becomes a Node; messages have children, scalars keep their literal text.
// Not part of the public API.
#include <string>
#include <string_view>
#include <vector>

namespace host::hdmap::pbtxt {

struct Node {
    std::string name;
    std::string value;  // a scalar's text: string contents unescaped, numbers and enum names verbatim
    bool is_message = false;
    std::vector<Node> children;
    int line = 0;

    const Node* child(std::string_view field) const;             // first; nullptr when absent
    std::vector<const Node*> all(std::string_view field) const;  // every repetition, in order
    // A scalar child as a number; fallback when absent, an hdmap::Error (naming file_for_messages) when not a
    // number.
    double number(std::string_view field, double fallback, const std::string& file_for_messages) const;
    std::string text(std::string_view field) const;  // "" when absent
};

// The returned root is a message holding the top-level fields. Throws hdmap::Error
// "<name_for_messages>:<line>: <what>" on a syntax error or truncated input.
Node parse(std::string_view text, const std::string& name_for_messages);

}  // namespace host::hdmap::pbtxt
