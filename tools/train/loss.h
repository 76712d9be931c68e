#pragma once
// Training losses of SIO-Net: L = L_R + semantic_weight * L_S (paper: "L = L_R + L_S").
// docs/design/training.md explains the choices.
#include <torch/torch.h>

#include <string>

namespace sio_train {

enum class ReconKind {
    bce,    // binary cross-entropy with pos_weight on the lane pixels (lanes are ~1% of pixels)
    focal,  // focal loss: alpha-balanced, (1 - p_t)^gamma down-weights the easy background
};
std::string recon_name(ReconKind k);
ReconKind parse_recon(const std::string& name);  // "bce" / "focal"; throws Error

struct LossOptions {
    ReconKind recon = ReconKind::bce;
    double pos_weight = 5.0;       // bce: weight of the positive (lane) term
    double focal_gamma = 2.0;      // focal
    double focal_alpha = 0.75;     // focal: weight of the positive term (1 - alpha on the background)
    double semantic_weight = 0.0;  // weight of L_S; 0 disables it (and skips its cost)
    // Weight of a soft Dice term (1 - soft Dice per class over the whole batch, against the dilated targets,
    // averaged over the classes): BCE scores every pixel alike, while IoU, the validation figure, is a ratio
    // over the few lane pixels; 0 disables it.
    double dice_weight = 0.0;
    int connectivity = 8;  // 8 or 4: which pixels form one cluster in the soft count
    // Training targets are the labels dilated by this many pixels (Chebyshev; a 1 px line becomes 2 r + 1 wide).
    // Labels are 1 px lines and imagery sits a pixel or two off them (misregistration, paint width, derived
    // aerial labels), so an exact 1 px target is not learnable; metrics always use the undilated labels.
    int label_dilate_px = 0;
};

struct LossTerms {
    torch::Tensor total, recon, semantic, dice;  // scalars; semantic and dice are 0 when disabled
};

// Throws Error("<who>: ...") unless ignore is [N, 1, H, W] with the logits' N, H and W (loss and metrics).
void check_ignore_mask(const torch::Tensor& ignore, const torch::Tensor& logits, const std::string& who);

// logits and target [N, C, H, W]; target values 0 or 1. ignore (optional) [N, 1, H, W], 1 = a pixel no class is
// scored on: it adds nothing to the reconstruction loss's sum and is left out of its normalization (the mean is
// over the other pixels x classes), and the semantic loss sees it as background in both prediction and target.
LossTerms compute_loss(const torch::Tensor& logits, const torch::Tensor& target, const LossOptions& options,
                       const torch::Tensor& ignore = {});

// 1 - soft Dice of sigmoid(logits) against target, per class over the batch (N, H, W summed), averaged over
// the classes; keep (optional, broadcast to logits): 0 leaves a pixel out of every sum. A class with no target
// and no prediction in the batch scores 0 loss (the +1 smoothing).
torch::Tensor dice_loss(const torch::Tensor& logits, const torch::Tensor& target, const torch::Tensor& keep = {});

// Expected Euler number of each [H, W] plane when pixel i is foreground independently with probability
// p[..., i] (Gray's bit quads over the zero-padded image): E = (n1 - n3 -/+ 2 nD) / 4 for 8 / 4
// connectivity. On a 0/1 image it is exactly (#connected components - #holes); lane markings have no
// holes, so it counts the clusters. Differentiable (a polynomial in p). p [N, C, H, W] -> [N, C].
torch::Tensor soft_cluster_count(const torch::Tensor& p, int connectivity = 8);

// The semantic loss: mean over tiles and classes of |n_p - n_t| / (|n_p| + |n_t| + 1), n_p = count of
// sigmoid(logits), n_t = count of the target.
// keep (optional, broadcast to logits): 0 zeroes a pixel in both images before counting.
torch::Tensor semantic_loss(const torch::Tensor& logits, const torch::Tensor& target, int connectivity = 8,
                            const torch::Tensor& keep = {});

}  // namespace sio_train
