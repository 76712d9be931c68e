#!/usr/bin/env python3
"""Independent reference for the pinned numbers in osm_test.cpp (not run by CTest).

Parses .osm XML (xml.etree) and .osm.pbf (a minimal protobuf decoder written here from the OSM PBF spec,
https://wiki.openstreetmap.org/wiki/PBF_Format) without libosmium, keeps ways whose highway tag is in the
default class list (not area=yes), drops consecutive duplicate nodes, and prints the road count, the number of
graph edges (ways split at nodes that end a way or are used more than once) and the total Vincenty length.

    python3 tests/host/osm/osm_reference.py ../shared/data/osm/liechtenstein/liechtenstein-2013-08-03.osm.pbf
"""
import math
import struct
import sys
import xml.etree.ElementTree as ET
import zlib

CLASSES = {"motorway", "trunk", "primary", "secondary", "tertiary", "residential", "unclassified",
           "motorway_link", "trunk_link", "primary_link", "secondary_link", "tertiary_link"}


def vincenty_m(lat1, lon1, lat2, lon2):
    a, f = 6378137.0, 1 / 298.257223563
    b = a * (1 - f)
    if lat1 == lat2 and lon1 == lon2:
        return 0.0
    L = math.radians(lon2 - lon1)
    U1 = math.atan((1 - f) * math.tan(math.radians(lat1)))
    U2 = math.atan((1 - f) * math.tan(math.radians(lat2)))
    sinU1, cosU1, sinU2, cosU2 = math.sin(U1), math.cos(U1), math.sin(U2), math.cos(U2)
    lam = L
    for _ in range(200):
        sinl, cosl = math.sin(lam), math.cos(lam)
        sin_s = math.hypot(cosU2 * sinl, cosU1 * sinU2 - sinU1 * cosU2 * cosl)
        if sin_s == 0:
            return 0.0
        cos_s = sinU1 * sinU2 + cosU1 * cosU2 * cosl
        sigma = math.atan2(sin_s, cos_s)
        sin_a = cosU1 * cosU2 * sinl / sin_s
        cos2a = 1 - sin_a * sin_a
        cos2sm = cos_s - 2 * sinU1 * sinU2 / cos2a if cos2a != 0 else 0.0
        C = f / 16 * cos2a * (4 + f * (4 - 3 * cos2a))
        prev = lam
        lam = L + (1 - C) * f * sin_a * (sigma + C * sin_s * (cos2sm + C * cos_s * (-1 + 2 * cos2sm * cos2sm)))
        if abs(lam - prev) < 1e-13:
            break
    u2 = cos2a * (a * a - b * b) / (b * b)
    A = 1 + u2 / 16384 * (4096 + u2 * (-768 + u2 * (320 - 175 * u2)))
    B = u2 / 1024 * (256 + u2 * (-128 + u2 * (74 - 47 * u2)))
    ds = B * sin_s * (cos2sm + B / 4 * (cos_s * (-1 + 2 * cos2sm * cos2sm) -
                                        B / 6 * cos2sm * (-3 + 4 * sin_s * sin_s) * (-3 + 4 * cos2sm * cos2sm)))
    return b * A * (sigma - ds)


# ---- minimal protobuf ----
def varint(buf, i):
    shift = result = 0
    while True:
        b = buf[i]
        i += 1
        result |= (b & 0x7F) << shift
        if b < 0x80:
            return result, i
        shift += 7


def fields(buf):
    i, n = 0, len(buf)
    while i < n:
        key, i = varint(buf, i)
        num, wt = key >> 3, key & 7
        if wt == 0:
            v, i = varint(buf, i)
        elif wt == 2:
            ln, i = varint(buf, i)
            v = buf[i:i + ln]
            i += ln
        elif wt == 1:
            v = buf[i:i + 8]
            i += 8
        elif wt == 5:
            v = buf[i:i + 4]
            i += 4
        else:
            raise ValueError("wire type %d" % wt)
        yield num, v


def packed(buf):
    i, out = 0, []
    while i < len(buf):
        v, i = varint(buf, i)
        out.append(v)
    return out


def zz(v):
    return (v >> 1) ^ -(v & 1)


def delta(vals):
    out, acc = [], 0
    for v in vals:
        acc += zz(v)
        out.append(acc)
    return out


def read_pbf(path):
    nodes, ways = {}, []
    data = open(path, "rb").read()
    i = 0
    while i < len(data):
        (hlen,) = struct.unpack(">i", data[i:i + 4])
        i += 4
        htype, dsize = None, 0
        for num, v in fields(data[i:i + hlen]):
            if num == 1:
                htype = bytes(v).decode()
            elif num == 3:
                dsize = v
        i += hlen
        blob = data[i:i + dsize]
        i += dsize
        raw = None
        for num, v in fields(blob):
            if num == 1:
                raw = bytes(v)
            elif num == 3:
                raw = zlib.decompress(v)
        if htype != "OSMData":
            continue
        strings, groups, gran, lat_off, lon_off = [], [], 100, 0, 0
        for num, v in fields(raw):
            if num == 1:
                strings = [bytes(s).decode() for n2, s in fields(v) if n2 == 1]
            elif num == 2:
                groups.append(v)
            elif num == 17:
                gran = v
            elif num == 19:
                lat_off = v
            elif num == 20:
                lon_off = v
        for g in groups:
            for num, v in fields(g):
                if num == 2:  # DenseNodes
                    ids = lats = lons = []
                    for n2, w in fields(v):
                        if n2 == 1:
                            ids = delta(packed(w))
                        elif n2 == 8:
                            lats = delta(packed(w))
                        elif n2 == 9:
                            lons = delta(packed(w))
                    for nid, la, lo in zip(ids, lats, lons):
                        nodes[nid] = (1e-9 * (lat_off + gran * la), 1e-9 * (lon_off + gran * lo))
                elif num == 1:  # Node
                    nid = la = lo = 0
                    for n2, w in fields(v):
                        if n2 == 1:
                            nid = zz(w)
                        elif n2 == 8:
                            la = zz(w)
                        elif n2 == 9:
                            lo = zz(w)
                    nodes[nid] = (1e-9 * (lat_off + gran * la), 1e-9 * (lon_off + gran * lo))
                elif num == 3:  # Way
                    wid, keys, vals, refs = 0, [], [], []
                    for n2, w in fields(v):
                        if n2 == 1:
                            wid = w
                        elif n2 == 2:
                            keys = packed(w)
                        elif n2 == 3:
                            vals = packed(w)
                        elif n2 == 8:
                            refs = delta(packed(w))
                    tags = {strings[k]: strings[x] for k, x in zip(keys, vals)}
                    ways.append((wid, tags, refs))
    return nodes, ways


def read_xml(path):
    nodes, ways = {}, []
    for el in ET.parse(path).getroot():
        if el.tag == "node":
            nodes[int(el.get("id"))] = (float(el.get("lat")), float(el.get("lon")))
        elif el.tag == "way":
            tags = {t.get("k"): t.get("v") for t in el.findall("tag")}
            ways.append((int(el.get("id")), tags, [int(n.get("ref")) for n in el.findall("nd")]))
    return nodes, ways


def main(path):
    nodes, ways = read_pbf(path) if path.endswith(".pbf") else read_xml(path)
    roads = []
    for wid, tags, refs in ways:
        if tags.get("highway") not in CLASSES or tags.get("area") == "yes":
            continue
        ids = []
        for r in refs:
            if r in nodes and (not ids or ids[-1] != r):
                ids.append(r)
        if len(ids) >= 2:
            roads.append(ids)
    uses = {}
    for ids in roads:
        for r in ids:
            uses[r] = uses.get(r, 0) + 1
    edges = sum(sum(1 for k in range(1, len(ids)) if k == len(ids) - 1 or uses[ids[k]] > 1) for ids in roads)
    total = sum(vincenty_m(*nodes[a], *nodes[b]) for ids in roads for a, b in zip(ids, ids[1:]))
    print("roads %d edges %d length_m %.3f" % (len(roads), edges, total))


if __name__ == "__main__":
    main(sys.argv[1])
