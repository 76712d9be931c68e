#include "engine/ops/variant.h"

namespace engine::ops {

Variant resolve(Variant requested, const vk::DeviceInfo& device) {
    if (requested != Variant::Auto) return requested;
    // The CPU kernels rely on an 8-wide subgroup (lavapipe's fixed size) and 64-bit integers (their stores); any
    // other CPU-class driver gets them only if it matches.
    if (device.device_class == vk::DeviceClass::Cpu && device.subgroup_size == 8 && device.shader_int64)
        return Variant::Cpu;
    return Variant::Gpu;
}

const char* variant_name(Variant v) {
    switch (v) {
        case Variant::Cpu: return "cpu";
        case Variant::Gpu: return "gpu";
        default: return "auto";
    }
}

std::optional<Variant> parse_variant(std::string_view name) {
    for (Variant v : {Variant::Auto, Variant::Cpu, Variant::Gpu})
        if (name == variant_name(v)) return v;
    return std::nullopt;
}

}  // namespace engine::ops
