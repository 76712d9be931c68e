#include "engine/reference/patch_embed.h"

#include <string>

#include "engine/reference/conv2d.h"
#include "engine/reference/layout.h"

namespace engine::reference {

Tensor patch_embed(const Tensor& x, const Tensor& w, const Tensor* b) {
    expect_rank(w, 4, "patch_embed weight");
    const int64_t p = w.dim(2);
    if (w.dim(3) != p || x.rank() != 4 || x.dim(2) % p != 0 || x.dim(3) % p != 0) {
        throw Error("patch_embed: input " + to_string(x.shape) + " with weight " + to_string(w.shape) +
                    " (needs square patches that tile the image)");
    }
    return image_to_tokens(conv2d(x, w, b, p, 0));
}

}  // namespace engine::reference
