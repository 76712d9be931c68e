#pragma once
// The safetensors container (https://github.com/huggingface/safetensors): an 8-byte little-endian header
// length N, N bytes of JSON {"name": {"dtype", "shape", "data_offsets": [begin, end]}, ...,
// "__metadata__": {string: string}}, then the raw little-endian tensor bytes; offsets are relative to the
// byte after the header. Reading checks the container only (offsets, sizes, dtypes); weights.h checks the
// contents against a config.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "engine/model/error.h"
#include "engine/reference/tensor.h"

namespace engine::model {

struct SafetensorsEntry {
    std::string name;
    std::string dtype;  // as stored: "F32", "F16", "BF16", "F64", "I64", ...
    reference::Shape shape;
    bool is_float = false;      // F32, F16, BF16 and F64 are converted to fp32 values
    std::vector<float> values;  // empty unless is_float
};

struct SafetensorsContents {
    std::map<std::string, std::string> metadata;
    std::vector<SafetensorsEntry> tensors;  // in file order
};

// Throws Error("<path>: ...") for unreadable files, a truncated or oversized header, invalid JSON, unknown
// dtypes, offsets that overlap, leave gaps, disagree with the shape, or run past the end of the file.
SafetensorsContents read_safetensors(const std::string& path);

// Writes F32 tensors in the given order with the metadata; throws Error when the file cannot be written.
struct NamedTensor {
    std::string name;
    const reference::Tensor* tensor;
};
void write_safetensors(const std::string& path, const std::map<std::string, std::string>& metadata,
                       const std::vector<NamedTensor>& tensors);

// IEEE half / bfloat16 bits to float (exact; subnormals, infinities and NaN preserved).
float half_to_float(uint16_t bits);
float bfloat16_to_float(uint16_t bits);

}  // namespace engine::model
