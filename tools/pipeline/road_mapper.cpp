#include "road_mapper.h"

#include "host/mapper/lane_points.h"

namespace pipeline {

RoadMapper::RoadMapper(const Region& region, const host::mapper::MapperConfig& config)
    : region_(region), config_(config), worker_([this] { work(); }) {
    for (const auto& t : region.tiles) ++tiles_left_[region.net.roads[t.road].way_id];
}

RoadMapper::~RoadMapper() {
    {
        std::lock_guard lock(mutex_);
        closing_ = true;
        queue_.clear();
    }
    changed_.notify_all();
    if (worker_.joinable()) worker_.join();
}

void RoadMapper::add(const std::vector<BatchTile>& tiles) {
    for (const BatchTile& t : tiles) {
        const auto& spec = region_.tiles[t.index];
        const int64_t road = region_.net.roads[spec.road].way_id;
        Job& job = open_[road];
        job.road_id = road;
        if (t.present) {
            job.tiles.push_back(&spec);
            job.probs.push_back(t.probs);
            job.image_index.push_back(next_image_index_++);
        } else {
            ++tiles_without_imagery_;
        }
        if (--tiles_left_[road] > 0) continue;
        if (job.tiles.empty()) {  // no tile of the road had imagery: map_roads never sees it either
            open_.erase(road);
            continue;
        }
        {
            std::unique_lock lock(mutex_);
            changed_.wait(lock, [&] { return queued_images_ < kMaxQueuedImages || error_; });
            queued_images_ += job.tiles.size();
            queue_.push_back(std::move(job));
        }
        open_.erase(road);
        changed_.notify_all();
    }
}

void RoadMapper::work() {
    for (;;) {
        Job job;
        {
            std::unique_lock lock(mutex_);
            changed_.wait(lock, [&] { return closing_ || !queue_.empty(); });
            if (queue_.empty()) return;
            job = std::move(queue_.front());
            queue_.pop_front();
        }
        std::vector<host::mapper::MappedLane> lanes;
        size_t points = 0;
        std::exception_ptr error;
        try {
            std::vector<host::mapper::LanePoint> pts;
            host::mapper::LaneImage li;  // one at a time, as map_roads converts them (probability = byte / 255)
            li.width = li.height = kTilePx;
            li.road_id = job.road_id;
            for (size_t i = 0; i < job.tiles.size(); ++i) {
                li.geometry = job.tiles[i]->geometry;
                li.prob.resize(job.probs[i].size());
                for (size_t k = 0; k < li.prob.size(); ++k) li.prob[k] = job.probs[i][k] / 255.0f;
                std::vector<uint8_t>().swap(job.probs[i]);
                host::mapper::append_lane_points(li, job.image_index[i], config_.threshold, pts);
            }
            points = pts.size();
            lanes = host::mapper::map_road(pts, job.road_id, config_);
        } catch (...) { error = std::current_exception(); }
        {
            std::lock_guard lock(mutex_);
            queued_images_ -= job.tiles.size();
            if (error) {
                if (!error_) error_ = error;
            } else {
                lane_points_ += points;
                lanes_[job.road_id] = std::move(lanes);
            }
        }
        changed_.notify_all();
    }
}

std::vector<host::mapper::MappedLane> RoadMapper::finish() {
    // Roads whose tiles never all came (none, for a complete run) are mapped with what they have, as map_roads
    // maps whatever images it is given.
    {
        std::lock_guard lock(mutex_);
        for (auto& [road, job] : open_) {
            if (job.tiles.empty()) continue;
            queued_images_ += job.tiles.size();
            queue_.push_back(std::move(job));
        }
        open_.clear();
        closing_ = true;
    }
    changed_.notify_all();
    worker_.join();
    if (error_) std::rethrow_exception(error_);
    std::vector<host::mapper::MappedLane> out;
    for (auto& [road, lanes] : lanes_)
        out.insert(out.end(), std::make_move_iterator(lanes.begin()), std::make_move_iterator(lanes.end()));
    return out;
}

}  // namespace pipeline
