#!/usr/bin/env bash
# Builds the seed corpora of the fuzz harnesses: OUT/<harness>/ (default build-fuzz/corpus) from
#  - tests/fuzz/seeds/<harness>/ (small hand-written inputs, in the repository),
#  - the raw-string inputs of the readers' own GoogleTests (R"(...)" literals in tests/host/...),
#  - small generated binaries (a batch file, safetensors, PNG, GeoTIFF: python3 below),
#  - ../shared/data when it is there: small files whole, large ones cut to their first bytes (libFuzzer mutates
#    from the seeds; a cut seed still reaches the reader's header and early records). Nothing of shared/ is ever
#    copied into the repository: the corpus lives in the build folder.
# Without ../shared/data only the repository's own seeds are made (a note says so).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="${1:-$root/build-fuzz/corpus}"
shared="${SIO_SHARED_DIR:-$root/../shared}/data"
max_bytes=${SIO_FUZZ_SEED_BYTES:-16384}

harnesses=(safetensors osm_xml osm_pbf geojson_roads geojson_map lanelet2 opendrive apollo argoverse aerial_lanes
           image geotiff run_json batch_file road_lanes config)
for h in "${harnesses[@]}"; do mkdir -p "$out/$h"; done

# 1. The repository's hand-written seeds.
for d in "$here"/seeds/*/; do
  h=$(basename "$d")
  find "$d" -maxdepth 1 -type f -exec cp -f {} "$out/$h/" \;
done

# 2. The tests' own inputs (raw strings), picked by what they look like; 3. generated binaries.
python3 - "$root" "$out" <<'PY'
import re, struct, sys, zlib, json, pathlib
root, out = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])

def put(h, name, data):
    (out / h / name).write_bytes(data if isinstance(data, bytes) else data.encode())

raw = re.compile(r'R"([^(\s]{0,16})\((.*?)\)\1"', re.S)
kinds = [  # (harness, test files, a test on the text)
    ("opendrive", ["tests/host/hdmap/opendrive_test.cpp"], lambda t: "<OpenDRIVE" in t),
    ("geojson_map", ["tests/host/hdmap/writers_test.cpp", "tests/host/hdmap/readers_test.cpp"], lambda t: '"Feature' in t),
    ("lanelet2", ["tests/host/hdmap/writers_test.cpp", "tests/host/hdmap/readers_test.cpp"], lambda t: "<osm" in t),
    ("apollo", ["tests/host/hdmap/map_test.cpp", "tests/host/hdmap/writers_test.cpp"], lambda t: "lane {" in t or "header {" in t),
    ("argoverse", ["tests/host/hdmap/writers_test.cpp", "tests/host/hdmap/readers_test.cpp"], lambda t: "lane_segments" in t),
    ("aerial_lanes", ["tests/host/hdmap/aerial_lanes_test.cpp"], lambda t: "meters_per_pixel" in t),
    ("geojson_roads", ["tests/host/osm/geojson_test.cpp"], lambda t: "coordinates" in t or "Feature" in t),
]
for h, files, want in kinds:
    n = 0
    for f in files:
        p = root / f
        if not p.exists():
            continue
        for m in raw.finditer(p.read_text()):
            if want(m.group(2)):
                put(h, f"test_{p.stem}_{n}", m.group(2)); n += 1

# A batch file of tiles 0 and 1 (batch_file.h, version 2): tile 0 with a lane image, tile 1 without; and one
# with neither; and the same as version 1 (no CRC).
def batch(tiles, v2=True):
    b = (b"SIL2" if v2 else b"SIOL") + struct.pack("<I", len(tiles))
    for i, present in tiles:
        b += struct.pack("<IB", i, 1 if present else 0)
        if present:
            b += bytes((x * 7) & 0xFF for x in range(3 * 256 * 256))
    return b + struct.pack("<I", zlib.crc32(b)) if v2 else b
put("batch_file", "b_present_absent.bin", batch([(0, True), (1, False)]))
put("batch_file", "b_absent.bin", batch([(0, False), (1, False)]))
put("batch_file", "b_v1.bin", batch([(0, False), (1, False)], v2=False))

# safetensors: two small F32 / F16 tensors, and a header with sio_config metadata (the shipped model's, when
# it is there: its header alone, so load_weights gets past the config).
def safetensors(tensors, meta):
    hdr, off, body = {"__metadata__": meta}, 0, b""
    for name, dtype, shape, data in tensors:
        hdr[name] = {"dtype": dtype, "shape": shape, "data_offsets": [off, off + len(data)]}
        off += len(data); body += data
    h = json.dumps(hdr).encode()
    return struct.pack("<Q", len(h)) + h + body
put("safetensors", "small.safetensors", safetensors(
    [("a.weight", "F32", [2, 3], struct.pack("<6f", *range(6))), ("b.bias", "F16", [2], struct.pack("<2H", 0x3C00, 0x7C00))],
    {"format": "pt"}))
model = root / "models" / "sio-lite.safetensors"
if model.exists():
    with open(model, "rb") as f:
        n = struct.unpack("<Q", f.read(8))[0]
        f.seek(0)
        put("safetensors", "sio_lite_header.safetensors", f.read(8 + n + 4096))

# A 4 x 4 RGB PNG and a 4 x 4 grey one.
def png(w, h, colour):
    ch = 3 if colour else 1
    rows = b"".join(b"\0" + bytes((x * 40 + y * 20 + c) & 0xFF for x in range(w) for c in range(ch)) for y in range(h))
    def chunk(t, d): return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2 if colour else 0, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))
put("image", "rgb4.png", png(4, 4, True))
put("image", "grey4.png", png(4, 4, False))

# An 8 x 8 RGB GeoTIFF, uncompressed, one strip, WGS84 (GeoKeys: geographic, EPSG 4326), little- and big-endian.
def geotiff(bo="<", w=8, h=8):
    pix = bytes((x * 30 + y * 10 + c * 80) & 0xFF for y in range(h) for x in range(w) for c in range(3))
    scale = struct.pack(bo + "3d", 1e-4, 1e-4, 0.0)
    tie = struct.pack(bo + "6d", 0, 0, 0, 11.5, 48.1, 0)
    keys = struct.pack(bo + "16H", 1, 1, 0, 3, 1024, 0, 1, 2, 1025, 0, 1, 1, 2048, 0, 1, 4326)
    bps = struct.pack(bo + "3H", 8, 8, 8)
    entries = [(256, 3, 1, w), (257, 3, 1, h), (258, 3, 3, bps), (259, 3, 1, 1), (262, 3, 1, 2), (273, 4, 1, None),
               (277, 3, 1, 3), (278, 3, 1, h), (279, 4, 1, len(pix)), (284, 3, 1, 1),
               (33550, 12, 3, scale), (33922, 12, 6, tie), (34735, 3, 16, keys)]
    ifd_off = 8
    ifd_len = 2 + 12 * len(entries) + 4
    extra, extra_off = b"", ifd_off + ifd_len
    blobs = {}
    for tag, typ, cnt, val in entries:
        if isinstance(val, bytes):
            blobs[tag] = extra_off + len(extra); extra += val
    pix_off = extra_off + len(extra)
    ifd = struct.pack(bo + "H", len(entries))
    for tag, typ, cnt, val in entries:
        if tag == 273: val = pix_off
        if isinstance(val, bytes):
            ifd += struct.pack(bo + "HHII", tag, typ, cnt, blobs[tag])
        elif typ == 3:
            ifd += struct.pack(bo + "HHIHH", tag, typ, cnt, val, 0)
        else:
            ifd += struct.pack(bo + "HHII", tag, typ, cnt, val)
    ifd += struct.pack(bo + "I", 0)
    head = (b"II*\0" if bo == "<" else b"MM\0*") + struct.pack(bo + "I", ifd_off)
    return head + ifd + extra + pix
put("geotiff", "wgs84_8x8_le.tif", geotiff("<"))
put("geotiff", "wgs84_8x8_be.tif", geotiff(">"))
put("image", "wgs84_8x8.tif", geotiff("<"))
# A PROJ grid-shift (CTable2) header named .tif that claims 200,000,000 x 2 cells: GDAL's CTable2 driver allocated
# a 1.6 GB line for such a header while opening (fuzz_geotiff, session 29); GeoTIFFs open with image drivers only.
ctable = bytearray(160)
ctable[0:9] = b"CTABLE V2"
ctable[96:128] = struct.pack("<4d", 0.28, 0.84, 1.7e-4, 1.7e-4)
ctable[128:136] = struct.pack("<2i", 200000000, 2)
put("geotiff", "ctable2_named_tif.tif", bytes(ctable))
PY

# 4. ../shared/data: the first max_bytes of each file (whole when smaller).
take() {  # harness file [bytes]
  local h=$1 f=$2 n=${3:-$max_bytes}
  [[ -f "$f" ]] && head -c "$n" "$f" > "$out/$h/shared_$(basename "$f")"
  return 0
}
if [[ -d "$shared" ]]; then
  for f in "$shared"/osm/*/*.osm; do take osm_xml "$f"; done
  for f in "$shared"/osm/*/*.osm.pbf; do take osm_pbf "$f" 262144; done
  for f in "$shared"/imagery/*/*.geojson "$shared"/imagery/*/*/*.geojson; do take geojson_roads "$f"; done
  take lanelet2 "$shared/hdmaps/lanelet2-karlsruhe/mapping_example.osm"
  take opendrive "$shared/hdmaps/opendrive-munich-mona/MONAEast.xodr"
  take apollo "$shared/hdmaps/apollo-borregas/base_map.txt"
  for f in "$shared"/hdmaps/argoverse2/*.json; do take argoverse "$f"; done
  for f in "$shared"/aerial-lanes/sat_{1,2,3}_lanes.json; do take aerial_lanes "$f"; done
  for f in "$shared"/aerial-lanes/sat_1.jpg "$shared"/aerial-crops-urbanlanegraph/*-rgb.png; do take image "$f"; break; done
  for f in "$shared"/aerial-crops-urbanlanegraph/*-rgb.png; do take image "$f"; break; done
  for f in "$shared"/imagery/*/*.tif "$shared"/imagery/*/*/*.tif; do take geotiff "$f"; done
else
  echo "make_corpus: no $shared: only the repository's own seeds" >&2
fi
for h in "${harnesses[@]}"; do
  printf '%s %s files %s bytes\n' "$h" "$(find "$out/$h" -type f | wc -l)" "$(du -sb "$out/$h" | cut -f1)"
done
