#include "engine/reference/embed.h"

#include <string>

namespace engine::reference {

void add_position_embed(Tensor& tokens, const Tensor& pos) {
    expect_rank(tokens, 3, "add_position_embed tokens");
    if (pos.shape != Shape{tokens.dim(1), tokens.dim(2)}) {
        throw Error("add_position_embed: tokens " + to_string(tokens.shape) + ", positions " + to_string(pos.shape));
    }
    for (int64_t k = 0; k < tokens.numel(); ++k) tokens.data[k] += pos.data[k % pos.numel()];
}

void add_inplace(Tensor& a, const Tensor& b) {
    if (a.shape != b.shape) throw Error("add: " + to_string(a.shape) + " + " + to_string(b.shape));
    for (int64_t k = 0; k < a.numel(); ++k) a.data[k] += b.data[k];
}

}  // namespace engine::reference
