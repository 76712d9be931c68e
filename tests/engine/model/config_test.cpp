// SioNetConfig: presets, JSON round trip and strictness, parameter list, parameter and FLOP counts.
#include "engine/model/config.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "engine/model/params.h"

namespace engine::model {
namespace {

TEST(SioNetConfig, PresetsAreValidAndRoundTripThroughJson) {
    for (const char* name : {"lite", "paper"}) {
        const SioNetConfig c = preset(name);
        EXPECT_NO_THROW(validate(c));
        EXPECT_EQ(config_from_json(to_json(c)), c) << name;
    }
    EXPECT_THROW(preset("huge"), Error);
}

TEST(SioNetConfig, PaperPresetHasThePapersShapes) {
    const SioNetConfig c = paper_config();
    EXPECT_EQ(c.patch_tokens(), 4096);
    EXPECT_EQ(c.tokens(), 4099);
    EXPECT_EQ(c.width, 784);
    EXPECT_EQ(c.depth, 5);
    EXPECT_EQ(c.bottleneck_size(), 4);
    EXPECT_EQ(c.encoder_channels, (std::vector<int64_t>{16, 16, 32, 64, 128, 256}));
    EXPECT_EQ(c.reducer_convs.size(), 4u);  // "four convolutional layers that halve image size"
    const SioNetConfig lite = lite_config();
    EXPECT_EQ(lite.tokens(), 259);
    EXPECT_EQ(lite.head_dim(), 32);
}

TEST(SioNetConfig, JsonReaderIsStrict) {
    nlohmann::json j = nlohmann::json::parse(to_json(lite_config()));
    auto expect_error = [](const nlohmann::json& doc, const std::string& fragment) {
        try {
            config_from_json(doc.dump(), "w.safetensors");
            ADD_FAILURE() << "no error for " << fragment;
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find("w.safetensors"), std::string::npos) << e.what();
        }
    };
    nlohmann::json missing = j;
    missing.erase("heads");
    expect_error(missing, "\"heads\" is missing");
    nlohmann::json unknown = j;
    unknown["dropout"] = 0.1;
    expect_error(unknown, "unknown config field \"dropout\"");
    nlohmann::json wrong_type = j;
    wrong_type["width"] = 128.5;
    expect_error(wrong_type, "\"width\" must be an integer");
    nlohmann::json bad_enum = j;
    bad_enum["norm"] = "layer";
    expect_error(bad_enum, "\"norm\" = \"layer\"");
    nlohmann::json bad_act = j;
    bad_act["activation"] = "swish";
    expect_error(bad_act, "swish");
    nlohmann::json bad_heads = j;
    bad_heads["heads"] = 3;
    expect_error(bad_heads, "heads must divide width");
    nlohmann::json bad_reducer = j;
    bad_reducer["reducer_convs"] = nlohmann::json::array({{{"channels", 64}, {"stride", 2}}});
    expect_error(bad_reducer, "reducer_convs take the 16x16 token grid to 8x8");
    nlohmann::json short_decoder = j;
    short_decoder["decoder_channels"] = {128, 64, 32, 16, 3};  // the paper's five: ends at 128x128
    expect_error(short_decoder, "decoder_channels needs one entry per encoder block");
    EXPECT_THROW(config_from_json("{not json"), Error);
}

TEST(ParameterList, NamesAreUniqueAndConventional) {
    for (const SioNetConfig& c : {lite_config(), paper_config()}) {
        std::set<std::string> names;
        for (const ParamSpec& p : parameter_list(c)) EXPECT_TRUE(names.insert(p.name).second) << p.name;
        for (const char* n :
             {"transformer.patch_embed.weight", "transformer.pos_embed", "transformer.road_embed.weight",
              "transformer.blocks.2.attn.in_proj.weight", "transformer.blocks.3.mlp.fc2.bias",
              "transformer.norm.weight", "reducer.convs.3.norm.running_var", "reducer.fc.weight",
              "cnn_enc.0.conv.weight", "cnn_enc.5.norm.running_mean", "decoder.0.up.weight", "decoder.4.norm.bias",
              "decoder.5.up.bias"}) {
            EXPECT_TRUE(names.count(n)) << c.name << ": " << n;
        }
        EXPECT_FALSE(names.count("decoder.5.norm.weight"));  // the output block has no norm
    }
}

TEST(ParameterList, ShapesFollowTheConfig) {
    const SioNetConfig c = lite_config();
    std::map<std::string, reference::Shape> s;
    for (const ParamSpec& p : parameter_list(c)) s[p.name] = p.shape;
    EXPECT_EQ(s["transformer.patch_embed.weight"], (reference::Shape{128, 3, 16, 16}));
    EXPECT_EQ(s["transformer.pos_embed"], (reference::Shape{256, 128}));
    EXPECT_EQ(s["transformer.blocks.0.attn.in_proj.weight"], (reference::Shape{384, 128}));
    EXPECT_EQ(s["transformer.blocks.0.mlp.fc1.weight"], (reference::Shape{512, 128}));
    EXPECT_EQ(s["reducer.fc.weight"], (reference::Shape{2048, 512}));  // 32 x 4 x 4 -> 128 x 4 x 4
    EXPECT_EQ(s["decoder.0.up.weight"], (reference::Shape{512, 256, 3, 3}));
    EXPECT_EQ(s["decoder.5.up.weight"], (reference::Shape{12, 32, 3, 3}));
    SioNetConfig t = c;
    t.up_kind = UpKind::conv_transpose;
    for (const ParamSpec& p : parameter_list(t)) s[p.name] = p.shape;
    EXPECT_EQ(s["decoder.0.up.weight"], (reference::Shape{256, 128, 2, 2}));
}

TEST(ParameterCount, PresetsAgreeWithTheMeasuredNotes) {
    // ../shared/notes/libtorch-cpu.md measured 67.3 M for the paper preset. Lite is ours: 4.59 M, so that the
    // shipped float32 weights stay under 20 MB (issue 6); the notes' 13.9 M lite had a 2048 -> 4096 reducer.fc.
    const double lite = static_cast<double>(parameter_count(lite_config()));
    const double paper = static_cast<double>(parameter_count(paper_config()));
    EXPECT_NEAR(lite / 1e6, 4.59, 0.01);
    EXPECT_LT(lite * 4, 20e6);
    EXPECT_NEAR(paper / 1e6, 67.3, 3.0);
}

TEST(FlopCount, TransformerOfThePaperPresetMatchesTheNotes) {
    const FlopCount f = count_flops(paper_config());
    EXPECT_NEAR(f.at("attention") / 1e9, 263.5, 0.1);
    EXPECT_NEAR(f.at("mlp") / 1e9, 201.6, 0.1);
    EXPECT_NEAR(f.at("attn_proj") / 1e9, 100.8, 0.1);
    EXPECT_NEAR(total(f) / 1e9, 574.9, 3.0);
    EXPECT_NEAR(total(count_flops(lite_config())) / 1e9, 1.218, 0.005);  // the notes' 1.27 before lite narrowed
}

}  // namespace
}  // namespace engine::model
