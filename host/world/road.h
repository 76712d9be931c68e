#pragma once
// A road centre line as OpenStreetMap maps it (one way), the common currency of the town generator, the lane
// graph derivation and the OSM simulation.
#include <string>

#include "host/world/polyline.h"

namespace host::world {

struct CentrelineRoad {
    Polyline centre_local;                      // metres in the region's local frame
    int from_junction = -1, to_junction = -1;   // shared end points (indices into a junction list); -1: none
    int lanes_forward = 1, lanes_backward = 1;  // along centre_local; 0 backward on one-way roads
    bool oneway = false, roundabout = false;
    std::string highway = "residential";
    int lanes() const { return lanes_forward + lanes_backward; }
};

}  // namespace host::world
