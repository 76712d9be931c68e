#include "engine/session/session.h"

#include "engine/session/network.h"

#include <algorithm>
#include <cstring>

namespace engine::session {

// One input/output slot: its own upload buffers, output buffer and recorded command buffers (one per batch
// size), so that one slot can be filled while the other runs.
struct Session::Slot {
    vk::Buffer bytes;
    vk::Buffer coeffs;
    vk::Buffer out;
    std::map<uint32_t, std::unique_ptr<vk::Recorder>> recorders;
    vk::Recorder* running = nullptr;
    uint32_t tiles = 0;

    Slot(vk::Context& ctx, uint64_t in_bytes, uint64_t coeff_bytes, uint64_t out_bytes)
        : bytes(ctx, in_bytes), coeffs(ctx, coeff_bytes), out(ctx, out_bytes) {}
};

Session::Session(vk::Context& ctx, const model::Weights& weights, const SessionOptions& options)
    : ctx_(ctx), options_(options) {
    try {
        net_ = std::make_unique<Network>(ctx, weights, options.max_batch, options.variant, options.half_weights);
    } catch (const vk::Error& e) { throw Error(std::string("session: ") + e.what()); }
    const uint64_t s = net_->image_size();
    const uint64_t in_bytes = (options.max_batch * s * s * 3 + 3) / 4 * 4;
    for (int i = 0; i < 2; ++i)
        slots_.push_back(
            std::make_unique<Slot>(ctx, in_bytes, options.max_batch * 16ull, output_floats(options.max_batch) * 4));
}

Session::~Session() {
    for (auto& s : slots_)
        if (s->running) s->running->wait();
}

const model::SioNetConfig& Session::config() const { return net_->config(); }
uint64_t Session::weight_bytes() const { return net_->weight_bytes(); }
uint64_t Session::activation_bytes() const {
    uint64_t io = 0;
    for (const auto& s : slots_) io += s->bytes.size() + s->coeffs.size() + s->out.size();
    return net_->activation_bytes() + io;
}
double Session::flops_per_tile() const { return net_->flops_per_tile(); }
ops::Variant Session::variant() const { return net_->variant(); }

size_t Session::output_floats(uint32_t tiles) const {
    const size_t s = net_->image_size();
    return size_t(tiles) * net_->out_channels() * s * s;
}

vk::Recorder& Session::recorder_for(Slot& slot, uint32_t tiles) {
    auto it = slot.recorders.find(tiles);
    if (it != slot.recorders.end()) return *it->second;
    auto rec = std::make_unique<vk::Recorder>(ctx_, options_.timestamps);
    rec->begin();
    const vk::BufferSlice bytes{&slot.bytes, 0, slot.bytes.size()}, coeffs{&slot.coeffs, 0, slot.coeffs.size()},
        out{&slot.out, 0, slot.out.size()};
    net_->record(*rec, bytes, coeffs, out, tiles);
    rec->end();
    return *slot.recorders.emplace(tiles, std::move(rec)).first->second;
}

void Session::submit(const model::TileBatch& tiles) {
    const auto& c = net_->config();
    if (tiles.count <= 0 || tiles.count > static_cast<int64_t>(options_.max_batch))
        throw Error("session: batch of " + std::to_string(tiles.count) + " tiles, the session takes 1.." +
                    std::to_string(options_.max_batch));
    const size_t s = static_cast<size_t>(c.image_size);
    const size_t n = static_cast<size_t>(tiles.count);
    if (tiles.rgb_hwc.size() != n * s * s * 3 || tiles.road_coeffs.size() != n * 3)
        throw Error("session: a batch of " + std::to_string(n) + " tiles needs " + std::to_string(n * s * s * 3) +
                    " image bytes and " + std::to_string(n * 3) + " coefficients");
    if (pending_.size() == slots_.size()) {  // both slots busy: the oldest must be collected first
        throw Error("session: two batches in flight; collect() before submitting a third");
    }
    Slot& slot = *slots_[next_slot_];
    next_slot_ = (next_slot_ + 1) % slots_.size();
    vk::upload(ctx_, {&slot.bytes, 0, slot.bytes.size()}, tiles.rgb_hwc.data(), tiles.rgb_hwc.size());
    vk::upload(ctx_, {&slot.coeffs, 0, slot.coeffs.size()}, tiles.road_coeffs.data(), tiles.road_coeffs.size() * 4);
    vk::Recorder& rec = recorder_for(slot, static_cast<uint32_t>(n));
    rec.submit();
    slot.running = &rec;
    slot.tiles = static_cast<uint32_t>(n);
    pending_.push_back(&slot);
}

void Session::collect(std::span<float> out) {
    if (pending_.empty()) throw Error("session: collect() without a submitted batch");
    Slot& slot = *pending_.front();
    pending_.pop_front();
    slot.running->wait();
    const size_t n = output_floats(slot.tiles);
    if (out.size() < n)
        throw Error("session: output span holds " + std::to_string(out.size()) + " floats, needs " + std::to_string(n));
    vk::download(ctx_, {&slot.out, 0, slot.out.size()}, out.data(), n * 4);
    last_timings_.clear();
    for (const auto& t : slot.running->timings()) last_timings_.push_back({t.label, t.device_ms});
    slot.running = nullptr;
}

void Session::run(const model::TileBatch& tiles, std::span<float> out) {
    submit(tiles);
    collect(out);
}

}  // namespace engine::session
