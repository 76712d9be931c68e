#pragma once
// The mapper stage run while lane images are still being inferred: each road (OSM way) is mapped on a worker
// thread as soon as the lane images of all its tiles are in, and only those of unfinished roads are held. The
// result is exactly host::mapper::map_roads over every lane image in tile order (roads are independent, lane
// points keep their image's position among the tiles with imagery, and the roads are concatenated in road-id
// order as map_roads does), whatever the order in which the roads finish.
#include "batch_file.h"
#include "stages.h"

#include "host/mapper/mapper.h"

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

namespace pipeline {

class RoadMapper {
public:
    RoadMapper(const Region& region, const host::mapper::MapperConfig& config);
    ~RoadMapper();
    RoadMapper(const RoadMapper&) = delete;
    RoadMapper& operator=(const RoadMapper&) = delete;

    // One batch's tiles, batches in tile order (the tiles of a kept batch file, or a newly inferred batch).
    void add(const std::vector<BatchTile>& tiles);
    // Waits for the last roads; the per-road lanes as map_roads returns them. Rethrows a worker's failure.
    std::vector<host::mapper::MappedLane> finish();

    size_t lane_points() const { return lane_points_; }
    size_t tiles_without_imagery() const { return tiles_without_imagery_; }

private:
    struct Job {
        int64_t road_id;
        std::vector<const host::tiling::TileSpec*> tiles;  // the road's tiles with imagery
        std::vector<std::vector<uint8_t>> probs;           // their lane images as stored (a quarter of floats)
        std::vector<int32_t> image_index;                  // each image's position among all tiles with imagery
    };
    // Queued lane images beyond which add() waits for the worker (re-mapping a finished folder reads batches
    // faster than they are mapped): 512 x 192 KB.
    static constexpr size_t kMaxQueuedImages = 512;
    void work();

    const Region& region_;
    const host::mapper::MapperConfig config_;
    std::map<int64_t, size_t> tiles_left_;  // per road: tiles not yet added
    std::map<int64_t, Job> open_;           // per road: the lane images added so far
    int32_t next_image_index_ = 0;
    size_t tiles_without_imagery_ = 0;

    std::mutex mutex_;
    std::condition_variable changed_;
    std::deque<Job> queue_;
    size_t queued_images_ = 0;
    bool closing_ = false;
    std::exception_ptr error_;
    std::map<int64_t, std::vector<host::mapper::MappedLane>> lanes_;  // per road, in road-id order
    size_t lane_points_ = 0;
    std::thread worker_;  // last: started after every other member exists
};

}  // namespace pipeline
