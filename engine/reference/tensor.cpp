#include "engine/reference/tensor.h"

#include <sstream>

namespace engine::reference {

int64_t numel_of(const Shape& shape) {
    int64_t n = 1;
    for (const int64_t d : shape) {
        if (d < 0) throw Error("tensor: negative dimension in shape " + to_string(shape));
        n *= d;
    }
    return n;
}

std::string to_string(const Shape& shape) {
    std::ostringstream s;
    s << '[';
    for (size_t i = 0; i < shape.size(); ++i) s << (i ? ", " : "") << shape[i];
    s << ']';
    return s.str();
}

Tensor::Tensor(Shape shape_, float fill) : shape(std::move(shape_)), data(static_cast<size_t>(numel_of(shape)), fill) {}

Tensor::Tensor(Shape shape_, std::vector<float> values) : shape(std::move(shape_)), data(std::move(values)) {
    if (numel_of(shape) != numel()) {
        throw Error("tensor: shape " + to_string(shape) + " needs " + std::to_string(numel_of(shape)) +
                    " values, got " + std::to_string(numel()));
    }
}

int64_t Tensor::dim(int64_t i) const {
    const int64_t r = rank();
    const int64_t k = i < 0 ? r + i : i;
    if (k < 0 || k >= r) throw Error("tensor: dimension " + std::to_string(i) + " of shape " + to_string(shape));
    return shape[static_cast<size_t>(k)];
}

void expect_rank(const Tensor& t, int64_t rank, const char* what) {
    if (t.rank() != rank) {
        throw Error(std::string(what) + ": expected rank " + std::to_string(rank) + ", got " + to_string(t.shape));
    }
}

void expect_vector(const Tensor& t, int64_t n, const char* what) {
    if (t.rank() != 1 || t.dim(0) != n) {
        throw Error(std::string(what) + ": shape " + to_string(t.shape) + ", expected [" + std::to_string(n) + "]");
    }
}

}  // namespace engine::reference
