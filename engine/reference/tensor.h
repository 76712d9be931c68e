#pragma once
// A plain fp32 tensor for the CPU reference: a shape and a row-major vector of values.
// Images are NCHW, token sequences [N, tokens, channels]; the last dimension is the contiguous one.
// This is the ground truth the Vulkan kernels are tested against, so it favours clarity over speed.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace engine::reference {

// Contract violations (mismatched shapes, bad arguments) of the reference ops; the message carries the shapes.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

using Shape = std::vector<int64_t>;

struct Tensor {
    Shape shape;
    std::vector<float> data;

    Tensor() = default;
    // All dimensions must be >= 0; values are `fill`.
    explicit Tensor(Shape shape_, float fill = 0.0f);
    Tensor(Shape shape_, std::vector<float> values);

    int64_t numel() const { return static_cast<int64_t>(data.size()); }
    int64_t rank() const { return static_cast<int64_t>(shape.size()); }
    // Size of dimension i; negative i counts from the end (-1 is the last dimension).
    int64_t dim(int64_t i) const;

    float* ptr() { return data.data(); }
    const float* ptr() const { return data.data(); }
};

// Product of the dimensions.
int64_t numel_of(const Shape& shape);
// "[2, 3, 4]" for error messages.
std::string to_string(const Shape& shape);
// Throws Error("<what>: expected rank <rank>, got <shape>") when t's rank differs.
void expect_rank(const Tensor& t, int64_t rank, const char* what);
// Throws unless t has shape [n] (a per-channel parameter).
void expect_vector(const Tensor& t, int64_t n, const char* what);

}  // namespace engine::reference
