// JSON form of SioNetConfig: every field written, every field required on read, unknown fields rejected,
// so that a weights file can never silently mean a different network than the one that wrote it.
#include <nlohmann/json.hpp>

#include <set>
#include <string>

#include "engine/model/config.h"

namespace engine::model {
namespace {

using Json = nlohmann::ordered_json;

template <class Enum>
Enum parse_enum(const std::string& text, std::initializer_list<std::pair<Enum, std::string>> names,
                const std::string& where, const char* field) {
    std::string all;
    for (const auto& [value, name] : names) {
        if (name == text) return value;
        all += (all.empty() ? "" : ", ") + name;
    }
    throw Error(where + ": config field \"" + field + "\" = \"" + text + "\" (expected one of " + all + ")");
}

NormKind parse_norm(const std::string& t, const std::string& where, const char* field) {
    return parse_enum<NormKind>(t,
                                {{NormKind::none, "none"},
                                 {NormKind::batch, "batch"},
                                 {NormKind::group, "group"},
                                 {NormKind::instance, "instance"}},
                                where, field);
}

// Reads fields of one JSON object, remembering which were used.
class Reader {
public:
    Reader(const Json& j, std::string where) : j_(j), where_(std::move(where)) {}

    const Json& get(const char* field) {
        used_.insert(field);
        const auto it = j_.find(field);
        if (it == j_.end()) throw Error(where_ + ": config field \"" + field + "\" is missing");
        return *it;
    }
    int64_t integer(const char* field) {
        const Json& v = get(field);
        if (!v.is_number_integer()) fail(field, "an integer");
        return v.get<int64_t>();
    }
    double number(const char* field) {
        const Json& v = get(field);
        if (!v.is_number()) fail(field, "a number");
        return v.get<double>();
    }
    bool boolean(const char* field) {
        const Json& v = get(field);
        if (!v.is_boolean()) fail(field, "true or false");
        return v.get<bool>();
    }
    std::string text(const char* field) {
        const Json& v = get(field);
        if (!v.is_string()) fail(field, "a string");
        return v.get<std::string>();
    }
    std::vector<int64_t> integers(const char* field) {
        const Json& v = get(field);
        std::vector<int64_t> out;
        if (!v.is_array()) fail(field, "an array of integers");
        for (const Json& e : v) {
            if (!e.is_number_integer()) fail(field, "an array of integers");
            out.push_back(e.get<int64_t>());
        }
        return out;
    }
    std::vector<double> numbers(const char* field) {
        const Json& v = get(field);
        std::vector<double> out;
        if (!v.is_array()) fail(field, "an array of numbers");
        for (const Json& e : v) {
            if (!e.is_number()) fail(field, "an array of numbers");
            out.push_back(e.get<double>());
        }
        return out;
    }
    Activation activation(const char* field) {
        const std::string t = text(field);
        try {
            return reference::parse_activation(t);
        } catch (const reference::Error& e) { throw Error(where_ + ": config field \"" + field + "\": " + e.what()); }
    }
    // Throws for the first field that was never read.
    void reject_unknown() const {
        for (const auto& [key, value] : j_.items()) {
            if (!used_.count(key)) throw Error(where_ + ": unknown config field \"" + key + "\"");
        }
    }
    [[noreturn]] void fail(const char* field, const char* expected) const {
        throw Error(where_ + ": config field \"" + field + "\" must be " + expected);
    }
    const std::string& where() const { return where_; }

private:
    const Json& j_;
    std::string where_;
    std::set<std::string> used_;
};

}  // namespace

std::string to_json(const SioNetConfig& c) {
    Json reducer = Json::array();
    for (const ReducerConv& r : c.reducer_convs) reducer.push_back({{"channels", r.channels}, {"stride", r.stride}});
    using reference::activation_name;
    const Json j = {
        {"name", c.name},
        {"image_size", c.image_size},
        {"in_channels", c.in_channels},
        {"input_mean", c.input_mean},
        {"input_std", c.input_std},
        {"road_coefficients", c.road_coefficients},
        {"road_coeff_scale", c.road_coeff_scale},
        {"patch_size", c.patch_size},
        {"width", c.width},
        {"depth", c.depth},
        {"heads", c.heads},
        {"mlp_hidden", c.mlp_hidden},
        {"mlp_activation", activation_name(c.mlp_activation)},
        {"pos_encoding", pos_encoding_name(c.pos_encoding)},
        {"ln_eps", c.ln_eps},
        {"final_norm", c.final_norm},
        {"reducer_convs", reducer},
        {"reducer_kernel", c.reducer_kernel},
        {"reducer_norm", norm_name(c.reducer_norm)},
        {"reducer_activation", activation_name(c.reducer_activation)},
        {"fusion_channels", c.fusion_channels},
        {"reducer_fc_activation", activation_name(c.reducer_fc_activation)},
        {"encoder_channels", c.encoder_channels},
        {"conv_kernel", c.conv_kernel},
        {"norm", norm_name(c.norm)},
        {"norm_groups", c.norm_groups},
        {"norm_eps", c.norm_eps},
        {"activation", activation_name(c.activation)},
        {"leaky_slope", c.leaky_slope},
        {"decoder_channels", c.decoder_channels},
        {"up_kind", up_kind_name(c.up_kind)},
        {"up_kernel", c.up_kernel},
        {"output_activation", activation_name(c.output_activation)},
    };
    return j.dump();
}

SioNetConfig config_from_json(std::string_view text, std::string_view where_view) {
    const std::string where(where_view);
    Json j;
    try {
        j = Json::parse(text);
    } catch (const nlohmann::json::exception& e) {
        throw Error(where + ": config is not valid JSON (" + e.what() + ")");
    }
    if (!j.is_object()) throw Error(where + ": config is not a JSON object");
    Reader r(j, where);
    SioNetConfig c;
    c.name = r.text("name");
    c.image_size = r.integer("image_size");
    c.in_channels = r.integer("in_channels");
    c.input_mean = r.numbers("input_mean");
    c.input_std = r.numbers("input_std");
    c.road_coefficients = r.integer("road_coefficients");
    c.road_coeff_scale = r.numbers("road_coeff_scale");
    c.patch_size = r.integer("patch_size");
    c.width = r.integer("width");
    c.depth = r.integer("depth");
    c.heads = r.integer("heads");
    c.mlp_hidden = r.integer("mlp_hidden");
    c.mlp_activation = r.activation("mlp_activation");
    c.pos_encoding = parse_enum<PosEncoding>(r.text("pos_encoding"),
                                             {{PosEncoding::learned, "learned"}, {PosEncoding::none, "none"}}, where,
                                             "pos_encoding");
    c.ln_eps = r.number("ln_eps");
    c.final_norm = r.boolean("final_norm");
    c.reducer_convs.clear();
    const Json& reducer = r.get("reducer_convs");
    if (!reducer.is_array()) r.fail("reducer_convs", "an array of {channels, stride}");
    for (const Json& e : reducer) {
        if (!e.is_object()) r.fail("reducer_convs", "an array of {channels, stride}");
        Reader rr(e, where + ": reducer_convs[]");
        c.reducer_convs.push_back({rr.integer("channels"), rr.integer("stride")});
        rr.reject_unknown();
    }
    c.reducer_kernel = r.integer("reducer_kernel");
    c.reducer_norm = parse_norm(r.text("reducer_norm"), where, "reducer_norm");
    c.reducer_activation = r.activation("reducer_activation");
    c.fusion_channels = r.integer("fusion_channels");
    c.reducer_fc_activation = r.activation("reducer_fc_activation");
    c.encoder_channels = r.integers("encoder_channels");
    c.conv_kernel = r.integer("conv_kernel");
    c.norm = parse_norm(r.text("norm"), where, "norm");
    c.norm_groups = r.integer("norm_groups");
    c.norm_eps = r.number("norm_eps");
    c.activation = r.activation("activation");
    c.leaky_slope = r.number("leaky_slope");
    c.decoder_channels = r.integers("decoder_channels");
    c.up_kind = parse_enum<UpKind>(
        r.text("up_kind"),
        {{UpKind::conv_pixel_shuffle, "conv_pixel_shuffle"}, {UpKind::conv_transpose, "conv_transpose"}}, where,
        "up_kind");
    c.up_kernel = r.integer("up_kernel");
    c.output_activation = r.activation("output_activation");
    r.reject_unknown();
    try {
        validate(c);
    } catch (const Error& e) { throw Error(where + ": " + e.what()); }
    return c;
}

}  // namespace engine::model
