#include "host/hdmap/pbtxt.h"

#include <cctype>

#include "host/hdmap/detail.h"
#include "host/hdmap/map.h"

namespace host::hdmap::pbtxt {
namespace {

enum class Tok { kEnd, kIdent, kNumber, kString, kSymbol };

class Lexer {
public:
    Lexer(std::string_view text, const std::string& name) : s_(text), name_(name) { next(); }

    Tok kind() const { return kind_; }
    const std::string& text() const { return text_; }
    int line() const { return tok_line_; }
    bool is(char symbol) const { return kind_ == Tok::kSymbol && text_[0] == symbol; }

    [[noreturn]] void fail(const std::string& what) const {
        throw Error(name_ + ":" + std::to_string(tok_line_) + ": malformed protobuf text: " + what);
    }

    void next() {
        skip_space();
        tok_line_ = line_;
        text_.clear();
        if (pos_ >= s_.size()) {
            kind_ = Tok::kEnd;
            return;
        }
        const char c = s_[pos_];
        if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
            while (pos_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[pos_])) || s_[pos_] == '_'))
                text_ += s_[pos_++];
            kind_ = Tok::kIdent;
        } else if (std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.') {
            while (pos_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[pos_])) || s_[pos_] == '.' ||
                                        s_[pos_] == '-' || s_[pos_] == '+'))
                text_ += s_[pos_++];
            kind_ = Tok::kNumber;
        } else if (c == '"' || c == '\'') {
            read_string(c);
            kind_ = Tok::kString;
        } else if (std::string_view("{}<>:;,[]").find(c) != std::string_view::npos) {
            text_ = std::string(1, c);
            ++pos_;
            kind_ = Tok::kSymbol;
        } else {
            fail(std::string("unexpected character '") + c + "'");
        }
    }

private:
    void skip_space() {
        while (pos_ < s_.size()) {
            const char c = s_[pos_];
            if (c == '\n') {
                ++line_;
                ++pos_;
            } else if (std::isspace(static_cast<unsigned char>(c))) {
                ++pos_;
            } else if (c == '#') {
                while (pos_ < s_.size() && s_[pos_] != '\n') ++pos_;
            } else {
                break;
            }
        }
    }

    void read_string(char quote) {
        ++pos_;
        while (true) {
            if (pos_ >= s_.size() || s_[pos_] == '\n') fail("unterminated string");
            char c = s_[pos_++];
            if (c == quote) return;
            if (c == '\\') {
                if (pos_ >= s_.size()) fail("unterminated string");
                const char e = s_[pos_++];
                switch (e) {
                    case 'n': c = '\n'; break;
                    case 't': c = '\t'; break;
                    case 'r': c = '\r'; break;
                    default: c = e;  // \\ \" \' ; octal and hex escapes do not occur in map files
                }
            }
            text_ += c;
        }
    }

    std::string_view s_;
    const std::string& name_;
    std::size_t pos_ = 0;
    int line_ = 1;
    int tok_line_ = 1;
    Tok kind_ = Tok::kEnd;
    std::string text_;
};

constexpr int kMaxDepth = 64;  // real maps nest ~8 deep; a bound keeps hostile input from blowing the stack

void parse_fields(Lexer& lx, Node& parent, char close, int depth);

void parse_scalar(Lexer& lx, Node& field) {
    if (lx.kind() == Tok::kString) {
        // Adjacent string literals concatenate, as in C.
        while (lx.kind() == Tok::kString) {
            field.value += lx.text();
            lx.next();
        }
        return;
    }
    if (lx.kind() != Tok::kNumber && lx.kind() != Tok::kIdent)
        lx.fail("expected a value for field '" + field.name + "'");
    field.value = lx.text();
    lx.next();
}

void parse_field(Lexer& lx, Node& parent, int depth) {
    if (lx.kind() != Tok::kIdent) lx.fail("expected a field name, got '" + lx.text() + "'");
    Node field;
    field.name = lx.text();
    field.line = lx.line();
    lx.next();
    const bool colon = lx.is(':');
    if (colon) lx.next();
    if (lx.is('{') || lx.is('<')) {
        if (depth >= kMaxDepth) lx.fail("messages nested too deep");
        const char close = lx.is('{') ? '}' : '>';
        lx.next();
        field.is_message = true;
        parse_fields(lx, field, close, depth + 1);
        parent.children.push_back(std::move(field));
    } else if (!colon) {
        lx.fail("expected ':' or '{' after '" + field.name + "'");
    } else if (lx.is('[')) {
        // A repeated scalar list: one node per element.
        lx.next();
        while (!lx.is(']')) {
            Node item;
            item.name = field.name;
            item.line = lx.line();
            parse_scalar(lx, item);
            parent.children.push_back(std::move(item));
            if (lx.is(','))
                lx.next();
            else if (!lx.is(']'))
                lx.fail("expected ',' or ']' in the list of '" + field.name + "'");
        }
        lx.next();
    } else {
        parse_scalar(lx, field);
        parent.children.push_back(std::move(field));
    }
    if (lx.is(',') || lx.is(';')) lx.next();
}

void parse_fields(Lexer& lx, Node& parent, char close, int depth) {
    while (true) {
        if (lx.kind() == Tok::kEnd) {
            if (close == 0) return;
            lx.fail("unexpected end of input: '" + parent.name + "' (line " + std::to_string(parent.line) +
                    ") is not closed");
        }
        if (close != 0 && lx.is(close)) {
            lx.next();
            return;
        }
        parse_field(lx, parent, depth);
    }
}

}  // namespace

const Node* Node::child(std::string_view field) const {
    for (const Node& c : children) {
        if (c.name == field) return &c;
    }
    return nullptr;
}

std::vector<const Node*> Node::all(std::string_view field) const {
    std::vector<const Node*> out;
    for (const Node& c : children) {
        if (c.name == field) out.push_back(&c);
    }
    return out;
}

double Node::number(std::string_view field, double fallback, const std::string& file) const {
    const Node* c = child(field);
    if (c == nullptr) return fallback;
    double v = 0.0;
    if (c->is_message || !detail::parse_double(c->value, v))
        throw Error(file + ":" + std::to_string(c->line) + ": field '" + c->name + "' is not a number");
    return v;
}

std::string Node::text(std::string_view field) const {
    const Node* c = child(field);
    return c == nullptr ? std::string() : c->value;
}

Node parse(std::string_view text, const std::string& name_for_messages) {
    Lexer lx(text, name_for_messages);
    Node root;
    root.is_message = true;
    parse_fields(lx, root, 0, 0);
    return root;
}

}  // namespace host::hdmap::pbtxt
