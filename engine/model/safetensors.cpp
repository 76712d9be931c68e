#include "engine/model/safetensors.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <bit>
#include <cstring>
#include <fstream>
#include <iterator>

namespace engine::model {
namespace {

using Json = nlohmann::json;

static_assert(std::endian::native == std::endian::little, "safetensors data is little-endian; add byte swaps");

constexpr uint64_t kMaxHeaderBytes = 100u << 20;  // the reference implementation's limit

// Bytes per element of the dtypes the format defines; 0 for unknown names.
size_t dtype_size(const std::string& dtype) {
    static const std::map<std::string, size_t> sizes{
        {"F64", 8}, {"F32", 4}, {"F16", 2}, {"BF16", 2}, {"I64", 8},  {"I32", 4},     {"I16", 2},    {"I8", 1},
        {"U8", 1},  {"U16", 2}, {"U32", 4}, {"U64", 8},  {"BOOL", 1}, {"F8_E4M3", 1}, {"F8_E5M2", 1}};
    const auto it = sizes.find(dtype);
    return it == sizes.end() ? 0 : it->second;
}

std::vector<float> to_float(const std::string& dtype, const unsigned char* p, size_t count) {
    std::vector<float> out(count);
    for (size_t i = 0; i < count; ++i) {
        if (dtype == "F32") {
            std::memcpy(&out[i], p + 4 * i, 4);
        } else if (dtype == "F64") {
            double v;
            std::memcpy(&v, p + 8 * i, 8);
            out[i] = static_cast<float>(v);
        } else {
            uint16_t bits;
            std::memcpy(&bits, p + 2 * i, 2);
            out[i] = dtype == "F16" ? half_to_float(bits) : bfloat16_to_float(bits);
        }
    }
    return out;
}

struct Span {
    uint64_t begin, end;
    size_t index;
};

SafetensorsEntry parse_entry(const std::string& path, const std::string& name, const Json& e, Span& span,
                             uint64_t data_bytes) {
    const std::string where = path + ": tensor \"" + name + "\": ";
    if (!e.is_object()) throw Error(where + "header entry is not an object");
    const auto dt = e.find("dtype"), sh = e.find("shape"), off = e.find("data_offsets");
    if (dt == e.end() || !dt->is_string()) throw Error(where + "missing or non-string \"dtype\"");
    if (sh == e.end() || !sh->is_array()) throw Error(where + "missing or non-array \"shape\"");
    if (off == e.end() || !off->is_array() || off->size() != 2)
        throw Error(where + "\"data_offsets\" is not [begin, end]");
    SafetensorsEntry out;
    out.name = name;
    out.dtype = dt->get<std::string>();
    const size_t esize = dtype_size(out.dtype);
    if (esize == 0) throw Error(where + "unknown dtype \"" + out.dtype + "\"");
    uint64_t count = 1;
    for (const Json& d : *sh) {
        if (!d.is_number_unsigned()) throw Error(where + "shape entries must be non-negative integers");
        const uint64_t v = d.get<uint64_t>();
        if (v != 0 && count > (uint64_t{1} << 40) / v) throw Error(where + "shape is absurdly large");
        count *= v;
        out.shape.push_back(static_cast<int64_t>(v));
    }
    for (const Json& o : *off) {
        if (!o.is_number_unsigned()) throw Error(where + "data_offsets must be non-negative integers");
    }
    span.begin = (*off)[0].get<uint64_t>();
    span.end = (*off)[1].get<uint64_t>();
    if (span.end < span.begin) throw Error(where + "data_offsets end before they begin");
    if (span.end > data_bytes) {
        throw Error(where + "data_offsets [" + std::to_string(span.begin) + ", " + std::to_string(span.end) +
                    ") run past the " + std::to_string(data_bytes) + " data bytes (truncated file?)");
    }
    if (span.end - span.begin != count * esize) {
        throw Error(where + "data_offsets hold " + std::to_string(span.end - span.begin) + " bytes but " + out.dtype +
                    " " + reference::to_string(out.shape) + " needs " + std::to_string(count * esize));
    }
    out.is_float = out.dtype == "F32" || out.dtype == "F16" || out.dtype == "BF16" || out.dtype == "F64";
    return out;
}

}  // namespace

float half_to_float(uint16_t h) {
    const uint32_t sign = static_cast<uint32_t>(h & 0x8000u) << 16;
    const uint32_t exp = (h >> 10) & 0x1fu, mant = h & 0x3ffu;
    uint32_t bits;
    if (exp == 0x1f) {
        bits = sign | 0x7f800000u | (mant << 13);  // inf / nan
    } else if (exp != 0) {
        bits = sign | ((exp + 112u) << 23) | (mant << 13);
    } else if (mant == 0) {
        bits = sign;
    } else {  // subnormal half: value mant * 2^-24, normal as float
        int e = -1;
        uint32_t m = mant;
        do {
            ++e;
            m <<= 1;
        } while ((m & 0x400u) == 0);
        bits = sign | ((112u - static_cast<uint32_t>(e)) << 23) | ((m & 0x3ffu) << 13);
    }
    return std::bit_cast<float>(bits);
}

float bfloat16_to_float(uint16_t bits) { return std::bit_cast<float>(static_cast<uint32_t>(bits) << 16); }

SafetensorsContents read_safetensors(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path + ": cannot open the weights file");
    const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (bytes.size() < 8)
        throw Error(path + ": " + std::to_string(bytes.size()) + " bytes, too short for a safetensors header");
    uint64_t header_len;
    std::memcpy(&header_len, bytes.data(), 8);
    if (header_len > kMaxHeaderBytes || header_len > bytes.size() - 8) {
        throw Error(path + ": header length " + std::to_string(header_len) + " exceeds the file (" +
                    std::to_string(bytes.size()) + " bytes): truncated or not safetensors");
    }
    Json header;
    try {
        header = Json::parse(bytes.begin() + 8, bytes.begin() + 8 + static_cast<std::ptrdiff_t>(header_len));
    } catch (const Json::exception& e) { throw Error(path + ": header is not valid JSON (" + e.what() + ")"); }
    if (!header.is_object()) throw Error(path + ": header is not a JSON object");
    const unsigned char* data = bytes.data() + 8 + header_len;
    const uint64_t data_bytes = bytes.size() - 8 - header_len;

    SafetensorsContents out;
    std::vector<Span> spans;
    for (const auto& [name, e] : header.items()) {
        if (name == "__metadata__") {
            if (!e.is_object()) throw Error(path + ": __metadata__ is not an object");
            for (const auto& [k, v] : e.items()) {
                if (!v.is_string()) throw Error(path + ": __metadata__ value \"" + k + "\" is not a string");
                out.metadata[k] = v.get<std::string>();
            }
            continue;
        }
        Span span{0, 0, out.tensors.size()};
        out.tensors.push_back(parse_entry(path, name, e, span, data_bytes));
        spans.push_back(span);
    }
    // The format requires the tensors to tile the data buffer exactly: no overlap, no gap, no trailing bytes.
    std::sort(spans.begin(), spans.end(), [](const Span& a, const Span& b) { return a.begin < b.begin; });
    uint64_t expect = 0;
    for (const Span& s : spans) {
        if (s.begin != expect) {
            throw Error(path + ": tensor \"" + out.tensors[s.index].name + "\": data_offsets begin at " +
                        std::to_string(s.begin) + ", expected " + std::to_string(expect) +
                        (s.begin < expect ? " (overlaps another tensor)" : " (gap in the data)"));
        }
        expect = s.end;
    }
    if (expect != data_bytes) {
        throw Error(path + ": " + std::to_string(data_bytes - expect) + " bytes after the last tensor");
    }
    for (const Span& s : spans) {
        SafetensorsEntry& t = out.tensors[s.index];
        if (t.is_float) t.values = to_float(t.dtype, data + s.begin, static_cast<size_t>(reference::numel_of(t.shape)));
    }
    return out;
}

void write_safetensors(const std::string& path, const std::map<std::string, std::string>& metadata,
                       const std::vector<NamedTensor>& tensors) {
    Json header = Json::object();
    header["__metadata__"] = metadata;
    uint64_t offset = 0;
    for (const NamedTensor& t : tensors) {
        if (t.name == "__metadata__" || header.contains(t.name))
            throw Error(path + ": duplicate tensor name \"" + t.name + "\"");
        const uint64_t bytes = 4 * static_cast<uint64_t>(t.tensor->numel());
        header[t.name] = {{"dtype", "F32"}, {"shape", t.tensor->shape}, {"data_offsets", {offset, offset + bytes}}};
        offset += bytes;
    }
    std::string text = header.dump();
    text.append((8 - text.size() % 8) % 8, ' ');  // pad so the data starts 8-byte aligned (allowed by the format)
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(path + ": cannot create the weights file");
    const uint64_t len = text.size();
    out.write(reinterpret_cast<const char*>(&len), 8);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    for (const NamedTensor& t : tensors) {
        out.write(reinterpret_cast<const char*>(t.tensor->ptr()), static_cast<std::streamsize>(4 * t.tensor->numel()));
    }
    out.close();
    if (!out) throw Error(path + ": write failed");
}

}  // namespace engine::model
