// The LibTorch SIO-Net against the engine's contract: parameter names and shapes (parameter_list), and the
// forward of the same weights against the engine's CPU reference forward.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/model/forward.h"
#include "engine/model/params.h"
#include "tools/train/model.h"
#include "tools/train/weights_io.h"
#include "train_test_util.h"

namespace sio_train {
namespace {

using engine::model::SioNetConfig;

// Variants that take every branch of the config: norms, up-steps, positional encoding, activations.
std::vector<SioNetConfig> variant_configs() {
    std::vector<SioNetConfig> out{testing::tiny_config()};
    SioNetConfig g = testing::tiny_config();
    g.name = "tiny-group";
    g.norm = engine::model::NormKind::group;
    g.reducer_norm = engine::model::NormKind::instance;
    g.up_kind = engine::model::UpKind::conv_transpose;
    g.pos_encoding = engine::model::PosEncoding::none;
    g.final_norm = false;
    g.activation = engine::model::Activation::leaky_relu;
    g.mlp_activation = engine::model::Activation::gelu_tanh;
    g.reducer_fc_activation = engine::model::Activation::silu;
    out.push_back(g);
    SioNetConfig n = testing::tiny_config();
    n.name = "tiny-nonorm";
    n.norm = engine::model::NormKind::none;
    n.reducer_norm = engine::model::NormKind::none;
    n.road_coeff_scale = {0.5, 2.0, 1.5};
    out.push_back(n);
    return out;
}

void expect_same_names_and_shapes(const SioNetConfig& c) {
    torch::manual_seed(0);
    SioNet model(c);
    std::map<std::string, std::pair<std::vector<int64_t>, bool>> torch_side, engine_side;
    for (const auto& p : model->named_parameters()) torch_side[p.key()] = {p.value().sizes().vec(), true};
    for (const auto& b : model->named_buffers()) torch_side[b.key()] = {b.value().sizes().vec(), false};
    for (const engine::model::ParamSpec& p : engine::model::parameter_list(c))
        engine_side[p.name] = {p.shape, p.trainable};
    EXPECT_EQ(torch_side, engine_side) << "config " << c.name;
    int64_t trainable = 0;
    for (const auto& p : model->parameters()) trainable += p.numel();
    EXPECT_EQ(trainable, engine::model::parameter_count(c)) << "config " << c.name;
}

TEST(TrainModel, NamesShapesAndTrainabilityMatchParameterList) {
    for (const SioNetConfig& c : variant_configs()) expect_same_names_and_shapes(c);
    expect_same_names_and_shapes(engine::model::lite_config());
    SioNetConfig paper = engine::model::paper_config();
    expect_same_names_and_shapes(paper);
}

double max_abs_diff(const engine::reference::Tensor& a, const engine::reference::Tensor& b) {
    EXPECT_EQ(a.shape, b.shape);
    double m = 0;
    for (size_t i = 0; i < a.data.size() && i < b.data.size(); ++i)
        m = std::max(m, std::abs(double(a.data[i]) - b.data[i]));
    return m;
}

TEST(TrainModel, ForwardMatchesTheEngineReferenceForEveryFormulation) {
    for (const SioNetConfig& c : variant_configs()) {
        const engine::model::Weights w = engine::model::random_weights(c, 11);
        const testing::Tiles tiles = testing::random_tiles(c, 3, 5);
        const engine::reference::Tensor expected = engine::model::forward(w, tiles.batch(3));
        for (const AttentionKind a : {AttentionKind::grouped_conv, AttentionKind::matmul}) {
            for (const LinearKind l : {LinearKind::conv1x1, LinearKind::matmul}) {
                SioNet model = model_from_weights(w, ModelOptions{a, l, 16});
                const engine::reference::Tensor got = libtorch_forward(*model, tiles.batch(3), 2);
                EXPECT_LT(max_abs_diff(got, expected), 2e-5)
                    << c.name << " attention " << attention_name(a) << " linear " << linear_name(l);
            }
        }
    }
}

TEST(TrainModel, LiteForwardMatchesTheEngineReference) {
    const SioNetConfig c = engine::model::lite_config();
    const engine::model::Weights w = engine::model::random_weights(c, 3);
    const testing::Tiles tiles = testing::random_tiles(c, 1, 9);
    SioNet model = model_from_weights(w);
    EXPECT_LT(max_abs_diff(libtorch_forward(*model, tiles.batch(1)), engine::model::forward(w, tiles.batch(1))), 1e-4);
}

TEST(TrainModel, ExportedWeightsRoundTrip) {
    const SioNetConfig c = testing::tiny_config();
    torch::manual_seed(4);
    SioNet model(c);
    const engine::model::Weights w = to_engine_weights(*model);
    SioNet copy = model_from_weights(w);
    const auto a = named_tensors(*model), b = named_tensors(*copy);
    ASSERT_EQ(a.size(), b.size());
    for (const auto& [name, t] : a) EXPECT_TRUE(torch::equal(t, b.at(name))) << name;
}

TEST(TrainModel, DerivedHeadServesTheSamplesMarkedDerived) {
    const SioNetConfig c = testing::tiny_config();
    ModelOptions with_head;
    with_head.derived_head = true;
    torch::manual_seed(6);
    SioNet plain(c);
    torch::manual_seed(6);
    SioNet model(c, with_head);
    model->eval();
    // The head is registered last: every engine tensor starts as in the model without it.
    const auto p = named_tensors(*plain), m = named_tensors(*model);
    EXPECT_EQ(m.size(), p.size() + 2);
    for (const auto& [name, t] : p) EXPECT_TRUE(torch::equal(t, m.at(name))) << name;
    ASSERT_TRUE(m.count("derived_head.weight"));
    const testing::Tiles tiles = testing::random_tiles(c, 4, 3);
    const torch::Tensor rgb =
        torch::from_blob(const_cast<uint8_t*>(tiles.rgb.data()), {4, c.image_size, c.image_size, 3}, torch::kUInt8)
            .clone();
    const torch::Tensor coeffs =
        torch::from_blob(const_cast<float*>(tiles.coeffs.data()), {4, c.road_coefficients}).clone();
    torch::NoGradGuard no_grad;
    const torch::Tensor x = model->normalize(rgb);
    const torch::Tensor own = model->forward(x, coeffs),
                        mixed = model->forward(x, coeffs, torch::tensor({0.f, 1.f, 0.f, 1.f}));
    EXPECT_TRUE(torch::equal(model->forward(x, coeffs, torch::zeros({4})), own));
    model->adopt_derived_head();  // what export --head derived writes
    const torch::Tensor derived = model->forward(x, coeffs);
    EXPECT_GT((derived - own).abs().max().item<float>(), 1e-3) << "the two heads start from different weights";
    for (int64_t i = 0; i < 4; ++i) {
        const torch::Tensor& want = i % 2 ? derived : own;
        EXPECT_LT((mixed[i] - want[i]).abs().max().item<float>(), 1e-6) << "sample " << i;
    }
}

TEST(TrainModel, RejectsWeightsOfAnotherConfig) {
    SioNet model(testing::tiny_config());
    EXPECT_THROW(load_engine_weights(*model, engine::model::random_weights(variant_configs()[1], 1)), Error);
}

// The fast formulations must give the gradients of the plain ones (a strided-view bug once gave the 1x1
// convolution wrong, run-dependent weight gradients while its forward was right).
TEST(TrainModel, GradientsMatchThePlainFormulations) {
    for (const SioNetConfig& c : variant_configs()) {
        const engine::model::Weights w = engine::model::random_weights(c, 13);
        const torch::Tensor rgb = torch::randint(0, 256, {3, c.image_size, c.image_size, 3}, torch::kUInt8);
        const torch::Tensor coeffs = torch::randn({3, 3});
        const torch::Tensor target =
            (torch::rand({3, c.out_channels(), c.image_size, c.image_size}) < 0.1).to(torch::kFloat);
        std::map<std::string, torch::Tensor> reference;
        for (const AttentionKind a : {AttentionKind::matmul, AttentionKind::grouped_conv}) {
            for (const LinearKind l : {LinearKind::matmul, LinearKind::conv1x1}) {
                SioNet model = model_from_weights(w, ModelOptions{a, l, 16});
                model->train();
                torch::binary_cross_entropy_with_logits(model->forward(model->normalize(rgb), coeffs), target)
                    .backward();
                for (const auto& p : model->named_parameters()) {
                    const torch::Tensor g = p.value().grad();
                    ASSERT_TRUE(g.defined()) << p.key();
                    if (reference.count(p.key()) == 0) {
                        reference[p.key()] = g.clone();
                        continue;
                    }
                    const double scale = reference[p.key()].abs().max().item<double>() + 1e-6;
                    EXPECT_LT((g - reference[p.key()]).abs().max().item<double>() / scale, 1e-3)
                        << c.name << " " << p.key() << " attention " << attention_name(a) << " linear "
                        << linear_name(l);
                }
            }
        }
    }
}

TEST(TrainModel, GradientsReachEveryParameter) {
    const SioNetConfig c = testing::tiny_config();
    torch::manual_seed(2);
    SioNet model(c);
    model->train();
    const torch::Tensor rgb = torch::randint(0, 256, {4, c.image_size, c.image_size, 3}, torch::kUInt8);
    const torch::Tensor logits = model->forward(model->normalize(rgb), torch::randn({4, 3}));
    logits.square().mean().backward();
    for (const auto& p : model->named_parameters()) {
        ASSERT_TRUE(p.value().grad().defined()) << p.key();
        EXPECT_GT(p.value().grad().abs().sum().item<double>(), 0.0) << p.key();
    }
}

}  // namespace
}  // namespace sio_train
