// safetensors weights: round trips, F16/BF16 reading, and one error per corruption, each naming the file
// and (where there is one) the tensor.
#include "engine/model/safetensors.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "engine/model/forward.h"
#include "engine/model/weights.h"
#include "model_test_util.h"

namespace engine::model {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using reference::Tensor;
using testing::tiny_config;

class SafetensorsTest : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() / ("sio_model_test_" + std::to_string(::getpid()));
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    std::string path(const std::string& name) const { return (dir_ / name).string(); }

    static std::vector<unsigned char> read_bytes(const std::string& p) {
        std::ifstream in(p, std::ios::binary);
        return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    }
    static void write_bytes(const std::string& p, const std::vector<unsigned char>& bytes) {
        std::ofstream(p, std::ios::binary)
            .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    }
    // Splits a file into its JSON header and data bytes, and joins them back.
    static void split(const std::vector<unsigned char>& bytes, Json& header, std::vector<unsigned char>& data) {
        uint64_t n;
        std::memcpy(&n, bytes.data(), 8);
        header = Json::parse(bytes.begin() + 8, bytes.begin() + 8 + static_cast<long>(n));
        data.assign(bytes.begin() + 8 + static_cast<long>(n), bytes.end());
    }
    static std::vector<unsigned char> join(const Json& header, const std::vector<unsigned char>& data) {
        const std::string text = header.dump();
        const uint64_t n = text.size();
        std::vector<unsigned char> out(8 + text.size() + data.size());
        std::memcpy(out.data(), &n, 8);
        std::memcpy(out.data() + 8, text.data(), text.size());
        if (!data.empty()) std::memcpy(out.data() + 8 + text.size(), data.data(), data.size());
        return out;
    }

    // Writes the tiny weights, lets `edit` corrupt header / data, and expects load_weights to fail with a
    // message containing the file name and `fragment`.
    template <class Edit>
    std::string edited_file(const std::string& name, Edit edit) {
        const std::string p = path(name + ".safetensors");
        save_weights(p, random_weights(tiny_config(), 1));
        Json header;
        std::vector<unsigned char> data;
        split(read_bytes(p), header, data);
        edit(header, data);
        write_bytes(p, join(header, data));
        return p;
    }
    template <class Edit>
    void expect_load_error(const std::string& name, Edit edit, const std::string& fragment) {
        expect_error(edited_file(name, edit), fragment);
    }
    static void expect_error(const std::string& p, const std::string& fragment) {
        try {
            load_weights(p);
            ADD_FAILURE() << "no error; expected \"" << fragment << "\"";
        } catch (const Error& e) {
            const std::string msg = e.what();
            EXPECT_NE(msg.find(p), std::string::npos) << msg;
            EXPECT_NE(msg.find(fragment), std::string::npos) << msg;
            EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
        }
    }

    fs::path dir_;
};

TEST_F(SafetensorsTest, LiteWeightsRoundTripExactly) {
    const Weights w = random_weights(lite_config(), 42);
    save_weights(path("lite.safetensors"), w);
    const Weights r = load_weights(path("lite.safetensors"));
    EXPECT_EQ(r.config, w.config);
    ASSERT_EQ(r.tensors.size(), w.tensors.size());
    for (const auto& [name, t] : w.tensors) {
        EXPECT_EQ(r.at(name).shape, t.shape) << name;
        EXPECT_EQ(r.at(name).data, t.data) << name;
    }
}

TEST_F(SafetensorsTest, HeaderIsTheStandardFormat) {
    save_weights(path("t.safetensors"), random_weights(tiny_config(), 2));
    const auto bytes = read_bytes(path("t.safetensors"));
    Json header;
    std::vector<unsigned char> data;
    split(bytes, header, data);
    EXPECT_EQ((8 + bytes.size() - data.size() - 8) % 8, 0u);  // data 8-byte aligned
    EXPECT_EQ(header["transformer.pos_embed"]["dtype"], "F32");
    EXPECT_EQ(header["transformer.pos_embed"]["shape"], Json::parse("[16, 16]"));
    EXPECT_EQ(config_from_json(header["__metadata__"]["sio_config"].get<std::string>()), tiny_config());
}

TEST_F(SafetensorsTest, HalfAndBfloatConvertExactly) {
    EXPECT_EQ(half_to_float(0x3c00), 1.0f);
    EXPECT_EQ(half_to_float(0xc000), -2.0f);
    EXPECT_EQ(half_to_float(0x7bff), 65504.0f);
    EXPECT_EQ(half_to_float(0x0001), std::ldexp(1.0f, -24));  // smallest subnormal
    EXPECT_EQ(half_to_float(0x03ff), std::ldexp(1023.0f, -24));
    EXPECT_TRUE(std::isinf(half_to_float(0x7c00)));
    EXPECT_TRUE(std::isnan(half_to_float(0x7e00)));
    EXPECT_EQ(bfloat16_to_float(0x3f80), 1.0f);
    EXPECT_EQ(bfloat16_to_float(0xc0a0), -5.0f);
}

TEST_F(SafetensorsTest, F16TensorsAreAcceptedAndConverted) {
    // Rewrite one tensor as F16 (values of 1.5 are exact in half precision) and fix the offsets.
    const std::string p = path("f16.safetensors");
    Weights w = random_weights(tiny_config(), 3);
    Tensor& t = w.tensors.at("cnn_enc.0.conv.bias");
    std::fill(t.data.begin(), t.data.end(), 1.5f);
    std::vector<NamedTensor> list;
    for (const ParamSpec& s : parameter_list(w.config)) {
        if (s.name != "cnn_enc.0.conv.bias") list.push_back({s.name, &w.at(s.name)});
    }
    write_safetensors(p, {{kConfigMetadataKey, to_json(w.config)}}, list);
    Json header;
    std::vector<unsigned char> data;
    split(read_bytes(p), header, data);
    const uint64_t begin = data.size();
    for (int64_t i = 0; i < t.numel(); ++i) {
        data.push_back(0x00);
        data.push_back(0x3e);  // 1.5 as IEEE half 0x3e00, little-endian
    }
    header["cnn_enc.0.conv.bias"] = {{"dtype", "F16"}, {"shape", t.shape}, {"data_offsets", {begin, data.size()}}};
    write_bytes(p, join(header, data));
    EXPECT_EQ(load_weights(p).at("cnn_enc.0.conv.bias").data, t.data);
}

TEST_F(SafetensorsTest, BatchNormCounterIsIgnoredButOtherIntegersAreNot) {
    const auto add_counter = [](Json& h, std::vector<unsigned char>& d) {
        const uint64_t b = d.size();
        d.resize(d.size() + 8, 0);
        h["cnn_enc.0.norm.num_batches_tracked"] = {
            {"dtype", "I64"}, {"shape", Json::array()}, {"data_offsets", {b, b + 8}}};
    };
    const Weights w = load_weights(edited_file("counter", add_counter));
    EXPECT_EQ(w.tensors.count("cnn_enc.0.norm.num_batches_tracked"), 0u);
    expect_load_error(
        "integer",
        [&](Json& h, std::vector<unsigned char>& d) {
            add_counter(h, d);
            h["cnn_enc.0.norm.running_mean"]["dtype"] = "I32";  // same size as F32
        },
        "tensor \"cnn_enc.0.norm.running_mean\" has dtype I32");
}

TEST_F(SafetensorsTest, MissingTensorIsNamed) {
    const std::string p = path("missing.safetensors");
    const Weights w = random_weights(tiny_config(), 6);
    std::vector<NamedTensor> list;
    for (const ParamSpec& s : parameter_list(w.config)) {
        if (s.name != "decoder.1.up.bias") list.push_back({s.name, &w.at(s.name)});
    }
    write_safetensors(p, {{kConfigMetadataKey, to_json(w.config)}}, list);
    expect_error(p, "tensor \"decoder.1.up.bias\" is missing (config \"tiny\" needs [16])");
}

TEST_F(SafetensorsTest, EachCorruptionGivesItsError) {
    expect_load_error(
        "gap", [](Json& h, auto&) { h.erase("decoder.1.up.bias"); }, "gap in the data");
    expect_load_error(
        "extra",
        [](Json& h, std::vector<unsigned char>& d) {
            const uint64_t b = d.size();
            d.resize(d.size() + 4, 0);
            h["decoder.9.up.bias"] = {{"dtype", "F32"}, {"shape", {1}}, {"data_offsets", {b, b + 4}}};
        },
        "unexpected tensor \"decoder.9.up.bias\"");
    expect_load_error(
        "shape",
        [](Json& h, auto&) {
            h["reducer.fc.weight"]["shape"] = {6 * 16 * 2, 8 * 16 / 2};
        },
        "tensor \"reducer.fc.weight\" has shape [192, 64] but config \"tiny\" needs [96, 128]");
    expect_load_error(
        "size",
        [](Json& h, auto&) {
            h["reducer.fc.weight"]["shape"] = {96, 127};
        },
        "tensor \"reducer.fc.weight\": data_offsets hold 49152 bytes but F32 [96, 127] needs 48768");
    expect_load_error(
        "past_end", [](Json& h, auto& d) { h["transformer.norm.bias"]["data_offsets"][1] = d.size() + 4; },
        "tensor \"transformer.norm.bias\": data_offsets");
    expect_load_error(
        "overlap",
        [](Json& h, auto&) {
            h["cnn_enc.1.conv.bias"]["data_offsets"] = h["cnn_enc.0.conv.bias"]["data_offsets"];
            h["cnn_enc.1.conv.bias"]["shape"] = h["cnn_enc.0.conv.bias"]["shape"];
        },
        "overlaps another tensor");
    expect_load_error(
        "trailing", [](Json&, std::vector<unsigned char>& d) { d.resize(d.size() + 4, 0); },
        "4 bytes after the last tensor");
    expect_load_error(
        "dtype", [](Json& h, auto&) { h["cnn_enc.0.conv.bias"]["dtype"] = "F31"; },
        "tensor \"cnn_enc.0.conv.bias\": unknown dtype \"F31\"");
    expect_load_error(
        "nan",
        [](Json& h, std::vector<unsigned char>& d) {
            const float nan = std::numeric_limits<float>::quiet_NaN();
            std::memcpy(d.data() + h["decoder.2.up.weight"]["data_offsets"][0].get<size_t>() + 8, &nan, 4);
        },
        "tensor \"decoder.2.up.weight\" has a non-finite value (nan) at flat index 2");
    expect_load_error(
        "inf",
        [](Json& h, std::vector<unsigned char>& d) {
            const float inf = -std::numeric_limits<float>::infinity();
            std::memcpy(d.data() + h["transformer.pos_embed"]["data_offsets"][0].get<size_t>(), &inf, 4);
        },
        "tensor \"transformer.pos_embed\" has a non-finite value (-inf) at flat index 0");
    expect_load_error(
        "no_config", [](Json& h, auto&) { h["__metadata__"].erase("sio_config"); },
        "no \"sio_config\" in __metadata__");
    expect_load_error(
        "bad_config",
        [](Json& h, auto&) {
            Json c = Json::parse(h["__metadata__"]["sio_config"].get<std::string>());
            c["width"] = 17;
            h["__metadata__"]["sio_config"] = c.dump();
        },
        "heads must divide width");
    expect_load_error(
        "config_mismatch",
        [](Json& h, auto&) {
            Json c = Json::parse(h["__metadata__"]["sio_config"].get<std::string>());
            c["mlp_hidden"] = 32;
            h["__metadata__"]["sio_config"] = c.dump();
        },
        "tensor \"transformer.blocks.0.mlp.fc1.weight\" has shape [24, 16] but config \"tiny\" needs [32, 16]");
    expect_load_error(
        "bad_var",
        [](Json& h, std::vector<unsigned char>& d) {
            const float v = -1.0f;
            std::memcpy(d.data() + h["cnn_enc.2.norm.running_var"]["data_offsets"][0].get<size_t>(), &v, 4);
        },
        "tensor \"cnn_enc.2.norm.running_var\" has a negative variance");
}

TEST_F(SafetensorsTest, BrokenContainersGiveTheirError) {
    const std::string p = path("broken.safetensors");
    save_weights(p, random_weights(tiny_config(), 4));
    const auto good = read_bytes(p);
    write_bytes(p, {good.begin(), good.begin() + 5});
    expect_error(p, "too short for a safetensors header");
    write_bytes(p, {good.begin(), good.begin() + 100});
    expect_error(p, "exceeds the file");
    write_bytes(p, {good.begin(), good.end() - 10});
    expect_error(p, "run past the");  // the last tensor is cut short
    auto bad_json = good;
    bad_json[8] = 'x';
    write_bytes(p, bad_json);
    expect_error(p, "header is not valid JSON");
    expect_error(path("absent.safetensors"), "cannot open");
}

// Issue 28: a header claiming 10^12 elements (4 TB of F32) is an Error before anything of that size is allocated;
// an allocation would throw std::bad_alloc instead, which is not an Error, so these would fail.
TEST_F(SafetensorsTest, HugeClaimedShapesAreRefusedWithoutAllocating) {
    const std::string p = path("huge.safetensors");
    const std::vector<unsigned char> data(16, 0);
    auto write_claim = [&](const Json& shape, uint64_t end) {
        Json header = {{"w", {{"dtype", "F32"}, {"shape", shape}, {"data_offsets", {0, end}}}}};
        write_bytes(p, join(header, data));
    };
    auto expect_refused = [&](const std::string& fragment) {
        try {
            (void)read_safetensors(p);
            ADD_FAILURE() << "no error; expected \"" << fragment << "\"";
        } catch (const Error& e) {
            const std::string msg = e.what();
            EXPECT_NE(msg.find(p), std::string::npos) << msg;
            EXPECT_NE(msg.find(fragment), std::string::npos) << msg;
        }
        expect_error(p, fragment);  // load_weights too
    };
    write_claim({1000000, 1000000}, uint64_t{4000000000000});  // offsets that agree with the claim
    expect_refused("run past the 16 data bytes");
    write_claim({1000000, 1000000}, 16);  // offsets that agree with the file
    expect_refused("needs 4000000000000");
    write_claim({1000000, 1000000, 1000000}, 16);  // 10^18: the count itself would overflow a byte size
    expect_refused("absurdly large");
}

TEST_F(SafetensorsTest, SaveRefusesWeightsThatDoNotMatchTheConfig) {
    Weights w = random_weights(tiny_config(), 5);
    w.tensors.at("decoder.0.up.bias").data[3] = std::numeric_limits<float>::infinity();
    EXPECT_THROW(save_weights(path("bad.safetensors"), w), Error);
    w = random_weights(tiny_config(), 5);
    w.tensors.erase("transformer.norm.weight");
    EXPECT_THROW(save_weights(path("bad.safetensors"), w), Error);
}

TEST(AverageWeights, IsTheElementwiseMeanOfModelsOfOneConfig) {
    const Weights a = random_weights(tiny_config(), 11), b = random_weights(tiny_config(), 12),
                  c = random_weights(tiny_config(), 13);
    const Weights m = average_weights({a, b, c});
    EXPECT_EQ(m.config, a.config);
    ASSERT_EQ(m.tensors.size(), a.tensors.size());
    double max_err = 0;
    for (const auto& [name, t] : m.tensors)
        for (int64_t i = 0; i < t.numel(); ++i) {
            const std::size_t k = static_cast<std::size_t>(i);
            const double want = (double(a.at(name).data[k]) + b.at(name).data[k] + c.at(name).data[k]) / 3;
            max_err = std::max(max_err, std::abs(t.data[k] - want) / (1 + std::abs(want)));
        }
    EXPECT_LT(max_err, 1e-6);
    // Two copies of one model average to that model, bit for bit.
    const Weights same = average_weights({a, a});
    for (const auto& [name, t] : same.tensors) EXPECT_EQ(t.data, a.at(name).data) << name;
    // The mean moved away from each input (not a copy of the first).
    EXPECT_NE(m.at("transformer.patch_embed.weight").data, a.at("transformer.patch_embed.weight").data);
    // Different configs, or nothing: an error.
    SioNetConfig other = tiny_config();
    other.mlp_hidden = 32;
    EXPECT_THROW(average_weights({a, random_weights(other, 1)}), Error);
    EXPECT_THROW(average_weights({}), Error);
}

}  // namespace
}  // namespace engine::model
