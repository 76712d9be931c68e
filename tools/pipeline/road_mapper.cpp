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
            host::mapper::LaneImage& li = job.images.emplace_back();
            li.width = li.height = kTilePx;
            li.prob.resize(t.probs.size());
            for (size_t k = 0; k < t.probs.size(); ++k) li.prob[k] = t.probs[k] / 255.0f;
            li.geometry = spec.geometry;
            li.road_id = road;
            job.image_index.push_back(next_image_index_++);
        } else {
            ++tiles_without_imagery_;
        }
        if (--tiles_left_[road] > 0) continue;
        if (job.images.empty()) {  // no tile of the road had imagery: map_roads never sees it either
            open_.erase(road);
            continue;
        }
        {
            std::lock_guard lock(mutex_);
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
        try {
            std::vector<host::mapper::LanePoint> pts;
            for (size_t i = 0; i < job.images.size(); ++i)
                host::mapper::append_lane_points(job.images[i], job.image_index[i], config_.threshold, pts);
            job.images.clear();
            std::vector<host::mapper::MappedLane> lanes = host::mapper::map_road(pts, job.road_id, config_);
            std::lock_guard lock(mutex_);
            lane_points_ += pts.size();
            lanes_[job.road_id] = std::move(lanes);
        } catch (...) {
            std::lock_guard lock(mutex_);
            if (!error_) error_ = std::current_exception();
        }
        changed_.notify_all();
    }
}

std::vector<host::mapper::MappedLane> RoadMapper::finish() {
    // Roads whose tiles never all came (none, for a complete run) are mapped with what they have, as map_roads
    // maps whatever images it is given.
    {
        std::lock_guard lock(mutex_);
        for (auto& [road, job] : open_)
            if (!job.images.empty()) queue_.push_back(std::move(job));
        open_.clear();
        closing_ = true;
    }
    changed_.notify_all();
    worker_.join();
    if (error_) std::rethrow_exception(error_);
    std::vector<host::mapper::MappedLane> out;
    for (auto& [road, lanes] : lanes_) out.insert(out.end(), std::make_move_iterator(lanes.begin()), std::make_move_iterator(lanes.end()));
    return out;
}

}  // namespace pipeline
