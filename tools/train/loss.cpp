#include "tools/train/loss.h"

#include "tools/train/model.h"

namespace sio_train {

std::string recon_name(ReconKind k) { return k == ReconKind::bce ? "bce" : "focal"; }
ReconKind parse_recon(const std::string& name) {
    if (name == "bce") return ReconKind::bce;
    if (name == "focal") return ReconKind::focal;
    throw Error("unknown reconstruction loss \"" + name + "\" (expected bce or focal)");
}

torch::Tensor soft_cluster_count(const torch::Tensor& p, int connectivity) {
    if (connectivity != 4 && connectivity != 8) throw Error("connectivity must be 4 or 8");
    const torch::Tensor q = torch::constant_pad_nd(p, {1, 1, 1, 1}, 0.0);
    const int64_t h = q.size(2), w = q.size(3);
    // Quad corners: a b over c d, one quad per (H + 1) x (W + 1) position.
    const torch::Tensor a = q.slice(2, 0, h - 1).slice(3, 0, w - 1), b = q.slice(2, 0, h - 1).slice(3, 1, w);
    const torch::Tensor c = q.slice(2, 1, h).slice(3, 0, w - 1), d = q.slice(2, 1, h).slice(3, 1, w);
    const torch::Tensor na = 1 - a, nb = 1 - b, nc = 1 - c, nd = 1 - d;
    const torch::Tensor ab = a * b, cd = c * d, nanb = na * nb, ncnd = nc * nd;
    // Probabilities that exactly one / exactly three corners are set, and of the two diagonal patterns.
    const torch::Tensor n1 = (a * nb + na * b) * ncnd + nanb * (c * nd + nc * d);
    const torch::Tensor n3 = (na * b + a * nb) * cd + ab * (nc * d + c * nd);
    const torch::Tensor diag = a * d * nb * nc + b * c * na * nd;
    const double sign = connectivity == 8 ? -2.0 : 2.0;
    return (n1 - n3 + sign * diag).sum({2, 3}) / 4.0;
}

torch::Tensor semantic_loss(const torch::Tensor& logits, const torch::Tensor& target, int connectivity,
                            const torch::Tensor& keep) {
    const torch::Tensor p = keep.defined() ? torch::sigmoid(logits) * keep : torch::sigmoid(logits);
    const torch::Tensor predicted = soft_cluster_count(p, connectivity);
    torch::Tensor wanted;
    {
        torch::NoGradGuard no_grad;
        wanted = soft_cluster_count(keep.defined() ? target * keep : target, connectivity);
    }
    // Relative error in [0, 1): small gradients while the output is a blur of thousands of soft clusters,
    // O(1 / count) once it is close to binary; so it need not be switched on late.
    return ((predicted - wanted).abs() / (predicted.abs() + wanted.abs() + 1)).mean();
}

torch::Tensor dice_loss(const torch::Tensor& logits, const torch::Tensor& target, const torch::Tensor& keep) {
    torch::Tensor p = torch::sigmoid(logits), t = target;
    if (keep.defined()) {
        p = p * keep;
        t = t * keep;
    }
    const std::vector<int64_t> dims{0, 2, 3};
    const torch::Tensor inter = (p * t).sum(dims), total = p.sum(dims) + t.sum(dims);
    return (1 - (2 * inter + 1) / (total + 1)).mean();
}

void check_ignore_mask(const torch::Tensor& ignore, const torch::Tensor& logits, const std::string& who) {
    if (ignore.dim() != 4 || ignore.size(0) != logits.size(0) ||
        (ignore.size(1) != 1 && ignore.size(1) != logits.size(1)) || ignore.size(2) != logits.size(2) ||
        ignore.size(3) != logits.size(3))
        throw Error(who + ": the ignore mask must be [N, 1 or C, H, W] like the logits");
}

LossTerms compute_loss(const torch::Tensor& logits, const torch::Tensor& label, const LossOptions& o,
                       const torch::Tensor& ignore) {
    LossTerms t;
    torch::Tensor keep, kept;  // keep: 1 where scored, [N, C, H, W]; kept: their number (at least 1)
    if (ignore.defined()) {
        check_ignore_mask(ignore, logits, "loss");
        keep = (1 - ignore).expand_as(logits);
        kept = keep.sum().clamp_min(1);
    }
    torch::Tensor target = label;
    if (o.label_dilate_px > 0) {
        torch::NoGradGuard no_grad;
        const int64_t r = o.label_dilate_px;
        target = torch::max_pool2d(label, {2 * r + 1, 2 * r + 1}, {1, 1}, {r, r});
    }
    if (o.recon == ReconKind::bce) {
        const torch::Tensor pos_weight = torch::full({1}, o.pos_weight);
        if (keep.defined())
            t.recon =
                torch::binary_cross_entropy_with_logits(logits, target, keep, pos_weight, at::Reduction::Sum) / kept;
        else
            t.recon = torch::binary_cross_entropy_with_logits(logits, target, {}, pos_weight);
    } else {
        // -alpha y (1 - p)^g log p - (1 - alpha) (1 - y) p^g log(1 - p), with log p = logsigmoid(z).
        const torch::Tensor p = torch::sigmoid(logits);
        const torch::Tensor pos = o.focal_alpha * target * (1 - p).pow(o.focal_gamma) * torch::log_sigmoid(logits);
        const torch::Tensor neg =
            (1 - o.focal_alpha) * (1 - target) * p.pow(o.focal_gamma) * torch::log_sigmoid(-logits);
        t.recon = keep.defined() ? -((pos + neg) * keep).sum() / kept : -(pos + neg).mean();
    }
    t.semantic = o.semantic_weight > 0 ? semantic_loss(logits, target, o.connectivity, keep) : torch::zeros({});
    t.dice = o.dice_weight > 0 ? dice_loss(logits, target, keep) : torch::zeros({});
    t.total = t.recon;
    if (o.semantic_weight > 0) t.total = t.total + o.semantic_weight * t.semantic;
    if (o.dice_weight > 0) t.total = t.total + o.dice_weight * t.dice;
    return t;
}

}  // namespace sio_train
