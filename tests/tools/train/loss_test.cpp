// Losses and metrics against brute force: the soft cluster count against connected-component labelling
// (binary images) and against the enumerated expectation (probabilities); metrics against plain loops.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tools/train/error.h"
#include "tools/train/loss.h"
#include "tools/train/metrics.h"

namespace sio_train {
namespace {

using Image = std::vector<std::vector<int>>;

// Components of pixels with value `fg` (in an image padded by one pixel of background) under 4- or
// 8-connectivity, by flood fill.
int components(const Image& img, int fg, int connectivity, bool drop_border_touching) {
    const int h = static_cast<int>(img.size()) + 2, w = static_cast<int>(img[0].size()) + 2;
    std::vector<std::vector<int>> v(h, std::vector<int>(w, 0)), seen(h, std::vector<int>(w, 0));
    for (int y = 0; y < h - 2; ++y)
        for (int x = 0; x < w - 2; ++x) v[y + 1][x + 1] = img[y][x];
    int count = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if (v[y][x] != fg || seen[y][x]) continue;
            bool border = false;
            std::vector<std::pair<int, int>> stack{{y, x}};
            seen[y][x] = 1;
            while (!stack.empty()) {
                auto [cy, cx] = stack.back();
                stack.pop_back();
                if (cy == 0 || cx == 0 || cy == h - 1 || cx == w - 1) border = true;
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        if ((dy == 0 && dx == 0) || (connectivity == 4 && dy != 0 && dx != 0)) continue;
                        const int ny = cy + dy, nx = cx + dx;
                        if (ny < 0 || nx < 0 || ny >= h || nx >= w || v[ny][nx] != fg || seen[ny][nx]) continue;
                        seen[ny][nx] = 1;
                        stack.push_back({ny, nx});
                    }
            }
            if (!(drop_border_touching && border)) ++count;
        }
    return count;
}

// Euler number: foreground components minus holes (background components under the dual connectivity).
int euler(const Image& img, int connectivity) {
    return components(img, 1, connectivity, false) - components(img, 0, connectivity == 8 ? 4 : 8, true);
}

torch::Tensor to_tensor(const Image& img) {
    const int64_t h = static_cast<int64_t>(img.size()), w = static_cast<int64_t>(img[0].size());
    torch::Tensor t = torch::zeros({1, 1, h, w});
    for (int64_t y = 0; y < h; ++y)
        for (int64_t x = 0; x < w; ++x) t[0][0][y][x] = img[static_cast<size_t>(y)][static_cast<size_t>(x)];
    return t;
}

TEST(SoftClusterCount, EqualsTheEulerNumberOfBinaryImages) {
    std::mt19937 rng(42);
    for (const int connectivity : {8, 4}) {
        for (int trial = 0; trial < 60; ++trial) {
            const int h = 1 + static_cast<int>(rng() % 13), w = 1 + static_cast<int>(rng() % 13);
            const double density = 0.1 + 0.6 * (trial % 7) / 6.0;
            Image img(static_cast<size_t>(h), std::vector<int>(static_cast<size_t>(w)));
            for (auto& row : img)
                for (int& v : row) v = std::uniform_real_distribution<double>(0, 1)(rng) < density ? 1 : 0;
            const double soft = soft_cluster_count(to_tensor(img), connectivity).item<double>();
            EXPECT_NEAR(soft, euler(img, connectivity), 1e-4) << "connectivity " << connectivity << " trial " << trial;
        }
    }
}

TEST(SoftClusterCount, CountsOneDiagonalLineAsOneClusterWith8Connectivity) {
    Image img(9, std::vector<int>(9, 0));
    for (int i = 0; i < 9; ++i) img[i][i] = 1;
    EXPECT_NEAR(soft_cluster_count(to_tensor(img), 8).item<double>(), 1.0, 1e-6);
    EXPECT_NEAR(soft_cluster_count(to_tensor(img), 4).item<double>(), 9.0, 1e-6);
}

TEST(SoftClusterCount, IsTheExpectedEulerNumberOfIndependentPixels) {
    std::mt19937 rng(7);
    const int h = 3, w = 3;
    std::vector<double> p(h * w);
    for (double& v : p) v = std::uniform_real_distribution<double>(0, 1)(rng);
    torch::Tensor pt = torch::zeros({1, 1, h, w}, torch::kDouble);
    for (int i = 0; i < h * w; ++i) pt[0][0][i / w][i % w] = p[static_cast<size_t>(i)];
    for (const int connectivity : {8, 4}) {
        double expected = 0;
        for (int mask = 0; mask < (1 << (h * w)); ++mask) {
            Image img(h, std::vector<int>(w));
            double prob = 1;
            for (int i = 0; i < h * w; ++i) {
                const int bit = (mask >> i) & 1;
                img[static_cast<size_t>(i / w)][static_cast<size_t>(i % w)] = bit;
                prob *= bit ? p[static_cast<size_t>(i)] : 1 - p[static_cast<size_t>(i)];
            }
            expected += prob * euler(img, connectivity);
        }
        EXPECT_NEAR(soft_cluster_count(pt, connectivity).item<double>(), expected, 1e-9) << connectivity;
    }
}

TEST(Loss, BceFocalAndSemanticTermsBehave) {
    torch::manual_seed(3);
    const torch::Tensor target = (torch::rand({2, 3, 16, 16}) < 0.05).to(torch::kFloat);
    const torch::Tensor good = (target * 2 - 1) * 8, bad = -good;
    for (const ReconKind k : {ReconKind::bce, ReconKind::focal}) {
        LossOptions o;
        o.recon = k;
        EXPECT_LT(compute_loss(good, target, o).recon.item<double>(),
                  compute_loss(bad, target, o).recon.item<double>());
    }
    LossOptions o;
    o.semantic_weight = 0;
    EXPECT_EQ(compute_loss(bad, target, o).semantic.item<double>(), 0.0);
    o.semantic_weight = 0.5;
    const LossTerms t = compute_loss(bad, target, o);
    EXPECT_GT(t.semantic.item<double>(), 0.0);
    EXPECT_NEAR(t.total.item<double>(), t.recon.item<double>() + 0.5 * t.semantic.item<double>(), 1e-6);
    EXPECT_NEAR(semantic_loss(good, target).item<double>(), 0.0, 1e-2);
    // pos_weight multiplies the positive term of the BCE.
    LossOptions w1, w5;
    w1.pos_weight = 1;
    w5.pos_weight = 5;
    const torch::Tensor ones = torch::ones({1, 1, 4, 4}), zero_logits = torch::zeros({1, 1, 4, 4});
    EXPECT_NEAR(compute_loss(zero_logits, ones, w5).recon.item<double>(),
                5 * compute_loss(zero_logits, ones, w1).recon.item<double>(), 1e-6);
}

TEST(Loss, DiceTermIsOneMinusThePerClassSoftDiceOfPlainLoops) {
    // 1 - (2 sum p t + 1) / (sum p + sum t + 1) per class over the batch, averaged over the classes, with the
    // kept pixels only; then compute_loss adds dice_weight times it to the reconstruction term.
    torch::manual_seed(11);
    const int64_t n = 2, c = 3, h = 5, w = 7;
    const torch::Tensor logits = torch::randn({n, c, h, w}) * 3;
    const torch::Tensor target = (torch::rand({n, c, h, w}) < 0.2).to(torch::kFloat);
    const torch::Tensor ignore = (torch::rand({n, 1, h, w}) < 0.3).to(torch::kFloat);
    for (const bool masked : {false, true}) {
        double expected = 0;
        for (int64_t k = 0; k < c; ++k) {
            double inter = 0, sum_p = 0, sum_t = 0;
            for (int64_t i = 0; i < n; ++i)
                for (int64_t y = 0; y < h; ++y)
                    for (int64_t x = 0; x < w; ++x) {
                        if (masked && ignore[i][0][y][x].item<float>() > 0.5f) continue;
                        const double p = 1.0 / (1.0 + std::exp(-logits[i][k][y][x].item<double>()));
                        const double t = target[i][k][y][x].item<double>();
                        inter += p * t;
                        sum_p += p;
                        sum_t += t;
                    }
            expected += (1 - (2 * inter + 1) / (sum_p + sum_t + 1)) / static_cast<double>(c);
        }
        const torch::Tensor keep = masked ? (1 - ignore).expand_as(logits) : torch::Tensor();
        EXPECT_NEAR(dice_loss(logits, target, keep).item<double>(), expected, 1e-5);
        LossOptions o;
        o.dice_weight = 0.5;
        const LossTerms t = masked ? compute_loss(logits, target, o, ignore) : compute_loss(logits, target, o);
        EXPECT_NEAR(t.dice.item<double>(), expected, 1e-5);
        EXPECT_NEAR(t.total.item<double>(), t.recon.item<double>() + 0.5 * expected, 1e-5);
    }
    // Perfect logits score near 0, inverted ones near 1; off by default.
    const torch::Tensor good = (target * 2 - 1) * 20;
    EXPECT_LT(dice_loss(good, target).item<double>(), 1e-3);
    EXPECT_GT(dice_loss(-good, target).item<double>(), 0.9);
    EXPECT_EQ(compute_loss(logits, target, LossOptions{}).dice.item<double>(), 0.0);
}

TEST(Loss, LabelDilationTrainsOnLinesWidenedByPlainLoops) {
    // A 1 px label dilated by r (Chebyshev) by plain loops; BCE against it must equal compute_loss with
    // label_dilate_px = r, and differ from the undilated loss.
    const int64_t h = 9, w = 11, r = 1;
    torch::Tensor label = torch::zeros({1, 1, h, w});
    label.index_put_({0, 0, 4, torch::indexing::Slice(2, 9)}, 1.0);
    label.index_put_({0, 0, 0, 0}, 1.0);
    torch::Tensor wide = torch::zeros({1, 1, h, w});
    for (int64_t y = 0; y < h; ++y)
        for (int64_t x = 0; x < w; ++x)
            for (int64_t dy = -r; dy <= r; ++dy)
                for (int64_t dx = -r; dx <= r; ++dx)
                    if (y + dy >= 0 && y + dy < h && x + dx >= 0 && x + dx < w &&
                        label[0][0][y + dy][x + dx].item<float>() > 0)
                        wide[0][0][y][x] = 1.0;
    torch::manual_seed(3);
    const torch::Tensor logits = torch::randn({1, 1, h, w});
    LossOptions o;
    o.pos_weight = 3;
    o.label_dilate_px = static_cast<int>(r);
    const double dilated = compute_loss(logits, label, o).recon.item<double>();
    const double expected =
        torch::binary_cross_entropy_with_logits(logits, wide, {}, torch::full({1}, 3.0)).item<double>();
    EXPECT_NEAR(dilated, expected, 1e-6);
    EXPECT_EQ(wide.sum().item<float>(), 3 * 9 + 4);  // the 7 px line -> 3 x 9, the corner pixel -> 2 x 2
    o.label_dilate_px = 0;
    EXPECT_GT(std::abs(compute_loss(logits, label, o).recon.item<double>() - dilated), 1e-3);
}

TEST(Loss, IgnoredPixelsAreLeftOutOfTheSumAndTheNormalization) {
    torch::manual_seed(7);
    const int64_t n = 2, c = 3, h = 16, w = 16;
    const torch::Tensor target = (torch::rand({n, c, h, w}) < 0.08).to(torch::kFloat);
    const torch::Tensor ignore = (torch::rand({n, 1, h, w}) < 0.2).to(torch::kFloat);
    const torch::Tensor logits = torch::randn({n, c, h, w});
    const torch::Tensor noise = 4 * torch::randn({n, c, h, w});
    const torch::Tensor on_ignored = logits + noise * ignore, elsewhere = logits + noise * (1 - ignore);
    for (const ReconKind k : {ReconKind::bce, ReconKind::focal}) {
        for (const int dilate : {0, 1}) {
            LossOptions o;
            o.recon = k;
            o.pos_weight = 3;
            o.label_dilate_px = dilate;
            o.semantic_weight = 0.5;
            const LossTerms base = compute_loss(logits, target, o, ignore);
            const LossTerms same = compute_loss(on_ignored, target, o, ignore);
            const LossTerms other = compute_loss(elsewhere, target, o, ignore);
            EXPECT_NEAR(same.recon.item<double>(), base.recon.item<double>(), 1e-6) << recon_name(k) << dilate;
            EXPECT_NEAR(same.semantic.item<double>(), base.semantic.item<double>(), 1e-6) << recon_name(k) << dilate;
            EXPECT_GT(std::abs(other.recon.item<double>() - base.recon.item<double>()), 1e-3)
                << recon_name(k) << dilate;
            // Without the mask the same change matters.
            EXPECT_GT(std::abs(compute_loss(on_ignored, target, o).recon.item<double>() -
                               compute_loss(logits, target, o).recon.item<double>()),
                      1e-3);
            // An empty mask is no mask.
            EXPECT_NEAR(compute_loss(logits, target, o, torch::zeros({n, 1, h, w})).recon.item<double>(),
                        compute_loss(logits, target, o).recon.item<double>(), 1e-6);
            // The gradient on ignored logits is zero.
            const torch::Tensor z = logits.clone().requires_grad_(true);
            compute_loss(z, target, o, ignore).total.backward();
            EXPECT_EQ((z.grad() * ignore).abs().sum().item<double>(), 0.0);
            EXPECT_GT((z.grad() * (1 - ignore)).abs().sum().item<double>(), 0.0);
        }
    }
    // The normalization: the mean over the kept pixels x classes, i.e. the plain loss of the kept elements alone.
    LossOptions o;
    o.pos_weight = 3;
    const torch::Tensor keep = (ignore < 0.5).expand_as(logits);
    const double expected = torch::binary_cross_entropy_with_logits(
                                logits.masked_select(keep), target.masked_select(keep), {}, torch::full({1}, 3.0))
                                .item<double>();
    EXPECT_NEAR(compute_loss(logits, target, o, ignore).recon.item<double>(), expected, 1e-6);
    o.recon = ReconKind::focal;
    const torch::Tensor p = torch::sigmoid(logits.masked_select(keep)), y = target.masked_select(keep);
    const double focal = -(o.focal_alpha * y * (1 - p).pow(2) * torch::log(p) +
                           (1 - o.focal_alpha) * (1 - y) * p.pow(2) * torch::log(1 - p))
                              .mean()
                              .item<double>();
    EXPECT_NEAR(compute_loss(logits, target, o, ignore).recon.item<double>(), focal, 1e-6);
    EXPECT_THROW(compute_loss(logits, target, o, torch::zeros({n, 2, h, w})), Error);
    // A per-class mask: each class plane keeps its own pixels, the mean is over the kept (pixel, class) elements.
    const torch::Tensor per_class = (torch::rand({n, c, h, w}) < 0.3).to(torch::kFloat);
    const torch::Tensor keep3 = per_class < 0.5;
    o.recon = ReconKind::bce;
    const double expected3 = torch::binary_cross_entropy_with_logits(
                                 logits.masked_select(keep3), target.masked_select(keep3), {}, torch::full({1}, 3.0))
                                 .item<double>();
    EXPECT_NEAR(compute_loss(logits, target, o, per_class).recon.item<double>(), expected3, 1e-6);
}

// Plain-loop confusion counts of class k, exact and tolerant (radius r), skipping pixels where ignore > 0.5
// (ignore may be undefined): the reference both metrics tests compare with.
struct PlainCounts {
    int64_t tp = 0, fp = 0, fn = 0, tn = 0, ttp = 0, tfp = 0, tfn = 0;
};
PlainCounts plain_counts(const torch::Tensor& logits, const torch::Tensor& target, const torch::Tensor& ignore,
                         int64_t k, int64_t r) {
    const int64_t n = logits.size(0), h = logits.size(2), w = logits.size(3);
    const auto ign = [&](int64_t b, int64_t y, int64_t x) {
        return ignore.defined() && ignore[b][ignore.size(1) == 1 ? 0 : k][y][x].item<float>() > 0.5;
    };
    const auto pred = [&](int64_t b, int64_t y, int64_t x) {
        return !ign(b, y, x) && logits[b][k][y][x].item<float>() > 0;
    };
    const auto lab = [&](int64_t b, int64_t y, int64_t x) {
        return !ign(b, y, x) && target[b][k][y][x].item<float>() > 0.5;
    };
    PlainCounts c;
    for (int64_t b = 0; b < n; ++b)
        for (int64_t y = 0; y < h; ++y)
            for (int64_t x = 0; x < w; ++x) {
                if (ign(b, y, x)) continue;
                const bool p = pred(b, y, x), l = lab(b, y, x);
                c.tp += p && l;
                c.fp += p && !l;
                c.fn += !p && l;
                c.tn += !p && !l;
                bool near_l = false, near_p = false;
                for (int64_t dy = -r; dy <= r; ++dy)
                    for (int64_t dx = -r; dx <= r; ++dx) {
                        const int64_t yy = y + dy, xx = x + dx;
                        if (yy < 0 || xx < 0 || yy >= h || xx >= w) continue;
                        near_l |= lab(b, yy, xx);
                        near_p |= pred(b, yy, xx);
                    }
                c.ttp += p && near_l;
                c.tfp += p && !near_l;
                c.tfn += l && !near_p;
            }
    return c;
}

void expect_counts(const ClassCounts& got, const PlainCounts& want) {
    EXPECT_EQ(got.tp, want.tp);
    EXPECT_EQ(got.fp, want.fp);
    EXPECT_EQ(got.fn, want.fn);
    EXPECT_EQ(got.tn, want.tn);
    EXPECT_EQ(got.tol_tp, want.ttp);
    EXPECT_EQ(got.tol_fp, want.tfp);
    EXPECT_EQ(got.tol_fn, want.tfn);
}

TEST(Metrics, IgnoredPixelsAreNotCounted) {
    torch::manual_seed(6);
    const int64_t n = 2, c = 3, h = 12, w = 10, r = 1;
    const torch::Tensor target = (torch::rand({n, c, h, w}) < 0.1).to(torch::kFloat);
    const torch::Tensor logits = torch::randn({n, c, h, w}) - 1.0;
    // One plane for every class, and one plane per class (the aerial tiles' unscored classes).
    const torch::Tensor one_plane = (torch::rand({n, 1, h, w}) < 0.25).to(torch::kFloat);
    const torch::Tensor per_class =
        (torch::rand({n, c, h, w}) < torch::tensor({0.1f, 1.0f, 0.3f}).view({1, c, 1, 1})).to(torch::kFloat);
    for (const torch::Tensor& ignore : {one_plane, per_class}) {
        Metrics m(c, r), changed(c, r), plain(c, r);
        m.add(logits, target, ignore);
        changed.add(logits + 30 * ignore, target, ignore);  // everything predicted on the ignored pixels
        plain.add(logits, target);
        const torch::Tensor full = ignore.expand_as(logits);
        const int64_t ignored = static_cast<int64_t>(full.sum().item<double>());
        EXPECT_EQ(m.ignored_pixels(), ignored);  // (pixel, class) elements
        EXPECT_NEAR(m.ignored_fraction(), static_cast<double>(ignored) / static_cast<double>(n * c * h * w), 1e-12);
        for (int64_t k = 0; k < c; ++k) {
            const ClassCounts& got = m.counts()[static_cast<size_t>(k)];
            const int64_t ignored_k = static_cast<int64_t>(full.select(1, k).sum().item<double>());
            EXPECT_EQ(got.tp + got.fp + got.fn + got.tn, n * h * w - ignored_k);
            expect_counts(got, plain_counts(logits, target, ignore, k, r));
            EXPECT_NEAR(changed.pixel_accuracy(k), m.pixel_accuracy(k), 1e-12);
            EXPECT_NEAR(changed.tolerant_iou(k), m.tolerant_iou(k), 1e-12);
            if (ignored_k < n * h * w) { EXPECT_NE(plain.counts()[static_cast<size_t>(k)].tn, got.tn); }
        }
        if (ignore.size(1) == c) {  // the fully ignored class scores nothing at all, and is left out of the means
            const ClassCounts& solid = m.counts()[1];
            EXPECT_EQ(solid.tp + solid.fp + solid.fn + solid.tn, 0);
            EXPECT_NEAR(m.miou(), 0.5 * (m.iou(0) + m.iou(2)), 1e-12);
            EXPECT_NEAR(m.tolerant_miou(), 0.5 * (m.tolerant_iou(0) + m.tolerant_iou(2)), 1e-12);
            EXPECT_NEAR(m.pixel_accuracy_mean(), 0.5 * (m.pixel_accuracy(0) + m.pixel_accuracy(2)), 1e-12);
        } else {
            EXPECT_NEAR(m.miou(), (m.iou(0) + m.iou(1) + m.iou(2)) / 3, 1e-12);
        }
    }
}

TEST(Metrics, MatchPlainLoopCounts) {
    torch::manual_seed(5);
    const int64_t n = 2, c = 3, h = 12, w = 10, r = 1;
    const torch::Tensor target = (torch::rand({n, c, h, w}) < 0.1).to(torch::kFloat);
    const torch::Tensor logits = torch::randn({n, c, h, w}) - 1.0;
    Metrics m(c, r);
    m.add(logits, target);
    for (int64_t k = 0; k < c; ++k) {
        const auto [tp, fp, fn, tn, ttp, tfp, tfn] = plain_counts(logits, target, torch::Tensor(), k, r);
        EXPECT_NEAR(m.iou(k), double(tp) / double(tp + fp + fn), 1e-12);
        EXPECT_NEAR(m.pixel_accuracy(k), double(tp + tn) / double(n * h * w), 1e-12);
        EXPECT_NEAR(m.tolerant_iou(k), double(ttp) / double(ttp + tfp + tfn), 1e-12);
    }
    // Class-agnostic: predicted where any class's logit is > 0, labelled where any class is.
    const torch::Tensor any_logit = std::get<0>(logits.max(1, true)), any_target = std::get<0>(target.max(1, true));
    const ClassCounts& a = m.any_lane();
    expect_counts(a, plain_counts(any_logit, any_target, torch::Tensor(), 0, r));
    EXPECT_GT(a.tp + a.fn, m.counts()[0].tp + m.counts()[0].fn);  // the union holds more label pixels than one class
    // found_by: label pixels of class k with a class-p prediction within r, by plain loops.
    for (int64_t k = 0; k < c; ++k)
        for (int64_t p = 0; p < c; ++p) {
            int64_t found = 0;
            for (int64_t b = 0; b < n; ++b)
                for (int64_t y = 0; y < h; ++y)
                    for (int64_t x = 0; x < w; ++x) {
                        if (target[b][k][y][x].item<float>() <= 0.5) continue;
                        bool near = false;
                        for (int64_t yy = std::max<int64_t>(0, y - r); yy <= std::min(h - 1, y + r); ++yy)
                            for (int64_t xx = std::max<int64_t>(0, x - r); xx <= std::min(w - 1, x + r); ++xx)
                                near |= logits[b][p][yy][xx].item<float>() > 0;
                        found += near;
                    }
            EXPECT_EQ(m.counts()[static_cast<size_t>(k)].found_by.at(static_cast<size_t>(p)), found)
                << k << " by " << p;
        }
}

}  // namespace
}  // namespace sio_train
