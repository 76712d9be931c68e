#pragma once
// Writing a large JSON document to a stream piece by piece, with the bytes that nlohmann::json's dump(indent)
// gives for the whole document: a 300 km region's map.geojson and lanes.geojson held ~80 MB of DOM, a copy
// of it and the dumped string at the export's peak. Pieces are dumped by nlohmann itself (numbers and strings
// come out as before); only the brackets, separators and indentation between them are written here, as
// nlohmann's serializer writes them (objects and arrays: "{\n", indent, "\"key\": ", ",\n", "\n", indent, "}";
// empty ones "{}" / "[]"; compact: no spaces or newlines). nlohmann orders an object's keys: give them sorted.
#include <cstddef>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <string_view>

namespace host::hdmap {

// An object or array being written at `depth` levels below the document's top, dumped with `indent` spaces per
// level (indent < 0: compact). Open it, write its members (objects: key() then a value; arrays: item()), close().
class JsonWriter {
public:
    JsonWriter(std::ostream& out, int indent, int depth, bool object)
        : out_(out), indent_(indent), depth_(depth), object_(object) {}

    // Object: starts a member; the value follows through value(), open_child() or raw text.
    void key(std::string_view k) {
        separate();
        out_ << nlohmann::json(k).dump() << (indent_ >= 0 ? ": " : ":");
    }
    // Array: starts an element.
    void item() { separate(); }
    // A member's or element's value, dumped as it would be at this depth.
    void value(const nlohmann::json& v) {
        const std::string text = v.dump(indent_);
        if (indent_ <= 0) {
            out_ << text;
            return;
        }
        const std::string pad(static_cast<std::size_t>(indent_ * (depth_ + 1)), ' ');
        std::size_t from = 0;  // a dumped string holds no raw newline: each one is the serializer's
        for (std::size_t nl = text.find('\n'); nl != std::string::npos; nl = text.find('\n', from)) {
            out_.write(text.data() + from, static_cast<std::streamsize>(nl + 1 - from));
            out_.write(pad.data(), static_cast<std::streamsize>(pad.size()));
            from = nl + 1;
        }
        out_.write(text.data() + from, static_cast<std::streamsize>(text.size() - from));
    }
    // A nested object or array as the next value (call after key() or item()).
    JsonWriter open_child(bool object) const { return JsonWriter(out_, indent_, depth_ + 1, object); }
    void close() {
        if (count_ == 0) {
            out_ << (object_ ? "{}" : "[]");
            return;
        }
        if (indent_ >= 0) out_ << '\n' << std::string(static_cast<std::size_t>(indent_ * depth_), ' ');
        out_ << (object_ ? '}' : ']');
    }

private:
    void separate() {
        if (count_ == 0)
            out_ << (object_ ? '{' : '[');
        else
            out_ << ',';
        if (indent_ >= 0) out_ << '\n' << std::string(static_cast<std::size_t>(indent_ * (depth_ + 1)), ' ');
        ++count_;
    }
    std::ostream& out_;
    int indent_, depth_;
    bool object_;
    std::size_t count_ = 0;
};

}  // namespace host::hdmap
