#pragma once
// `sio-mapper run` and `merge` as compositions of the stages (stages.h): OSM roads + imagery -> tiles along the
// roads -> lane images (SIO-Net on the Vulkan device, or the ground truth rasterized: the paper's "mapper fed
// ground-truth lane images") -> the mapper -> a georeferenced lane map (GeoJSON, Lanelet2) and a report.
//
// Every stage reads and writes explicit files in the output folder, so a killed run resumes where it stopped and
// a region can be split into shards that run on different machines:
//   run.json            the manifest: inputs, settings, stage status (run_folder.h)
//   lanes/b%06d.bin     lane images of one batch of tiles (batch_file.h), written atomically
//   road_lanes.json     the lanes of each road before joining (what a merge reads of a shard)
//   map.geojson, map.osm, timings.json, report.md (+ pictures)
#include "config.h"

namespace pipeline {

// The whole run over one region or shard: checks the inputs (InputError, files.h), then lane images, mapping,
// exports and the report. Throws std::runtime_error for other failures.
RunResult run_region(const RunConfig& config);

// The map of a region from its finished shards (config.merge_shards; merge_config() builds the config). Every
// shard's run lock is held while its folder is read.
RunResult merge_region(const RunConfig& config);

// `sio-mapper merge`: under the shards' locks, reads the shard set once, takes the region's config from it
// (merge_config; without `score` the ground truth is left out) and merges.
RunResult merge_shards(const std::vector<std::string>& dirs, const std::string& out, bool score);

// run_region, or merge_region when config.merge_shards is set.
RunResult run_pipeline(const RunConfig& config);

}  // namespace pipeline
