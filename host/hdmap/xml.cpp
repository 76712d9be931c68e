#include "host/hdmap/xml.h"

#include <expat.h>

#include <climits>

#include "host/hdmap/map.h"

namespace host::hdmap::xml {
namespace {

struct ParseState {
    Document doc;
    std::vector<Element*> stack;  // open elements; pointers stay valid because a parent's children vector
                                  // only grows after the current child has closed
    XML_Parser parser = nullptr;
};

void on_start(void* user, const XML_Char* name, const XML_Char** attrs) {
    auto* st = static_cast<ParseState*>(user);
    Element* e = nullptr;
    if (st->stack.empty()) {
        e = &st->doc.root;
    } else {
        st->stack.back()->children.emplace_back();
        e = &st->stack.back()->children.back();
    }
    e->name = name;
    e->line = static_cast<int>(XML_GetCurrentLineNumber(st->parser));
    for (int i = 0; attrs[i] != nullptr; i += 2) e->attributes.emplace_back(attrs[i], attrs[i + 1]);
    st->stack.push_back(e);
}

void on_end(void* user, const XML_Char*) { static_cast<ParseState*>(user)->stack.pop_back(); }

void on_text(void* user, const XML_Char* s, int len) {
    auto* st = static_cast<ParseState*>(user);
    if (!st->stack.empty()) st->stack.back()->text.append(s, static_cast<std::size_t>(len));
}

void on_comment(void* user, const XML_Char* data) { static_cast<ParseState*>(user)->doc.comments.emplace_back(data); }

}  // namespace

const std::string* Element::attribute(std::string_view key) const {
    for (const auto& [k, v] : attributes) {
        if (k == key) return &v;
    }
    return nullptr;
}

const Element* Element::child(std::string_view child_name) const {
    for (const Element& c : children) {
        if (c.name == child_name) return &c;
    }
    return nullptr;
}

Document parse(const std::string& text, const std::string& name_for_messages) {
    if (text.size() > static_cast<std::size_t>(INT_MAX)) throw Error(name_for_messages + ": XML file too large");
    ParseState st;
    st.parser = XML_ParserCreate(nullptr);
    if (st.parser == nullptr) throw Error(name_for_messages + ": cannot create an XML parser");
    XML_SetUserData(st.parser, &st);
    XML_SetElementHandler(st.parser, on_start, on_end);
    XML_SetCharacterDataHandler(st.parser, on_text);
    XML_SetCommentHandler(st.parser, on_comment);
    const XML_Status status = XML_Parse(st.parser, text.data(), static_cast<int>(text.size()), XML_TRUE);
    if (status != XML_STATUS_OK) {
        const std::string msg = name_for_messages + ":" + std::to_string(XML_GetCurrentLineNumber(st.parser)) +
                                ": malformed XML: " + XML_ErrorString(XML_GetErrorCode(st.parser));
        XML_ParserFree(st.parser);
        throw Error(msg);
    }
    XML_ParserFree(st.parser);
    return std::move(st.doc);
}

std::string escape(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    for (char c : text) {
        switch (c) {
            case '&': out += "&amp;"; break;
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '\'': out += "&apos;"; break;
            case '"': out += "&quot;"; break;
            default: out += c;
        }
    }
    return out;
}

}  // namespace host::hdmap::xml
