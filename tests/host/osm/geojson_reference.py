#!/usr/bin/env python3
"""Independent reference for the pinned numbers of geojson_test.cpp (not run by CTest).

Reads a GeoJSON file of road lines with the json module (no project code): one road per LineString and per
MultiLineString part, consecutive duplicate positions dropped, nodes identified by exact (lon, lat); prints the
road count, the lane counts (lanes, else SpaceNet's lane_number), the classes (highway, else SpaceNet's road_type
mapped to OSM; only the default kept classes), the number of road-graph vertices (positions that end a road or are used more than once) and
edges, and the total Vincenty length.

    python3 tests/host/osm/geojson_reference.py \
        ../shared/data/imagery/spacenet-vegas/AOI_2_Vegas_img0_ground_truth_randomized.geojson
"""
import collections
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from osm_reference import CLASSES, vincenty_m  # noqa: E402

SPACENET = {"1": "motorway", "2": "primary", "3": "secondary", "4": "tertiary", "5": "residential",
            "6": "unclassified", "7": "track"}


def main(path):
    doc = json.load(open(path))
    roads, lanes, classes = [], collections.Counter(), collections.Counter()
    for f in doc["features"]:
        g, p = f.get("geometry"), f.get("properties") or {}
        if not g or g["type"] not in ("LineString", "MultiLineString"):
            continue
        parts = [g["coordinates"]] if g["type"] == "LineString" else g["coordinates"]
        n = p.get("lanes") if p.get("lanes") not in (None, "", "None") else p.get("lane_number")
        cls = p.get("highway") if p.get("highway") not in (None, "", "None") else SPACENET.get(str(p.get("road_type")))
        if cls is not None and cls not in CLASSES:  # the default kept classes; no class at all = a road
            continue
        for c in parts:
            pts = []
            for q in c:
                q = (q[0], q[1])
                if not pts or pts[-1] != q:
                    pts.append(q)
            if len(pts) >= 2:
                roads.append(pts)
                lanes[str(n)] += 1
                classes[cls] += 1
    uses = collections.Counter(q for r in roads for q in r)
    vertices = {q for r in roads for k, q in enumerate(r) if k == 0 or k == len(r) - 1 or uses[q] > 1}
    edges = sum(sum(1 for k in range(1, len(r)) if k == len(r) - 1 or uses[r[k]] > 1) for r in roads)
    total = sum(vincenty_m(a[1], a[0], b[1], b[0]) for r in roads for a, b in zip(r, r[1:]))
    print("roads %d vertices %d edges %d length_m %.3f" % (len(roads), len(vertices), edges, total))
    print("lanes", dict(sorted(lanes.items())), "classes", dict(sorted(classes.items())))


if __name__ == "__main__":
    main(sys.argv[1])
