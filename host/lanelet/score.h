#pragma once
// How well built lanelets reproduce a ground-truth lane map: lanes matched by centre line, successor pairs
// reproduced, and routes between lanes that the truth connects. Pure. docs/design/lanelet.md "Scoring".
#include <string>
#include <utility>
#include <vector>

#include "host/hdmap/map.h"

namespace host::lanelet {

struct ScoreConfig {
    double match_m = 1.0;            // a true centre-line sample is covered by a built lane centre line this close
    double max_angle_deg = 45.0;     // ... that runs the same way within this angle
    double min_share = 0.8;          // a true lane is matched when this share of its samples is covered
    double sample_m = 1.0;           // sample spacing along the true centre lines
    double end_probe_m = 2.0;        // successor pairs are probed this far inside the two lanes' shared end
    int max_hops = 3;                // a reproduced pair: the built lane at A's end reaches the one at B's start
                                     // in at most this many successor steps (pieces may be cut elsewhere)
    std::vector<std::string> kinds;  // true lanes of these kinds only (Lane::kind); empty: all
    // Routes start at this many scored true lanes at most, evenly spaced in lane order (0: all). Routes from every
    // lane are quadratic in the map (28 M of them in a 100 km town); real maps and the demo have fewer lanes.
    int max_route_sources = 1000;
};

struct Score {
    int true_lanes = 0, matched_lanes = 0;
    int true_junction_lanes = 0, matched_junction_lanes = 0;
    int built_lanes = 0, built_matched = 0;  // built lanes covering >= min_share of their length by a true lane
    int true_pairs = 0, pairs_found = 0;     // successor pairs of true lanes
    int route_sources = 0;                   // the true lanes A that routes start at (max_route_sources)
    long long routes = 0, routes_found = 0;  // (A, B) with B reachable from A in the truth, A != B
    long long routes_matched = 0, routes_matched_found = 0;  // ... of those whose A and B are both matched
    std::vector<int> unmatched;                              // true lanes not matched (indices into truth.lanes)
    std::vector<std::pair<int, int>> missing_pairs;          // true successor pairs not reproduced
    double lane_share() const { return true_lanes ? double(matched_lanes) / true_lanes : 0.0; }
    double pair_share() const { return true_pairs ? double(pairs_found) / true_pairs : 0.0; }
    double route_share() const { return routes ? double(routes_found) / double(routes) : 0.0; }
    // Routing alone: the share of routes between matched lanes that the built graph has.
    double matched_route_share() const {
        return routes_matched ? double(routes_matched_found) / double(routes_matched) : 0.0;
    }
    double built_share() const { return built_lanes ? double(built_matched) / built_lanes : 0.0; }
};

Score score_lanelets(const hdmap::Map& truth, const hdmap::Map& built, const ScoreConfig& config = {});

// One line of figures for logs and docs.
std::string to_string(const Score& s);

}  // namespace host::lanelet
