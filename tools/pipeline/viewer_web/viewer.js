// The sio-mapper viewer: draws viewer/data.js (window.SIO_VIEWER_DATA, written by tools/pipeline/viewer.cpp) with
// Leaflet's canvas renderer (one canvas for every line: a city's 10^4 lines as SVG elements would be slow), over
// the run's imagery tiles. Leaflet simplifies each line per zoom level (Douglas-Peucker in screen pixels).
// window.SIO_VIEWER exposes the map, the layers and drawn() for tests (tests/tools/viewer_check.py); `drawn` is
// set, with the time since navigation in drawn_ms, once every layer that is on is on the canvas.
(function () {
  'use strict';
  const state = (window.SIO_VIEWER = { drawn: false, drawn_ms: null, layers: {}, map: null, phases_ms: {} });
  state.phases_ms.scripts_loaded = performance.now();  // Leaflet and data.js parsed
  const D = window.SIO_VIEWER_DATA;
  const note = document.getElementById('note');
  document.getElementById('panel-toggle').addEventListener('click', () => {
    document.body.classList.toggle('panel-hidden');
    if (state.map) state.map.invalidateSize();
  });
  if (typeof L === 'undefined' || !D) {
    note.textContent = (D && D.base_note) || 'The viewer could not load Leaflet or its data (viewer/).';
    return;
  }
  note.textContent = D.base_note || '';

  const esc = (v) => String(v).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' })[c]);
  const fmt = (v, digits) => (v === null || v === undefined ? 'n/a' : typeof v === 'number' ? +v.toFixed(digits) : v);

  // Line styles by marking type: the colours of overview.png (report.cpp).
  const TYPE_COLOUR = {
    white_solid: '#ffffff', white_broken: '#ff78ff', yellow_solid: '#ffd200', yellow_broken: '#ffd200',
    double_yellow: '#ffd200',
  };
  const LAYERS = [
    // key, label, on at start, style, popup title
    ['tiles', 'tile footprints', false, () => ({ color: '#4a90e2', weight: 1, fill: false }), 'tile'],
    ['roads', 'OSM roads (centre lines)', false, () => ({ color: '#9a9a9a', weight: 2, opacity: 0.7 }), 'road'],
    ['truth', 'ground truth', true, () => ({ color: '#00dcff', weight: 1.5 }), 'ground-truth line'],
    ['lanelets', 'lanelets (lane graph, arrows: driving direction)', true,
      (p) => ({ color: p.is_intersection ? '#b3ff66' : '#44d444', weight: 1.2 }), 'lanelet'],
    ['lines', 'lane lines (map.geojson)', true,
      (p) => ({ color: TYPE_COLOUR[p.type] || '#aaaaaa', weight: 2.5 }), 'lane line'],
    ['unmatched_truth', 'missed: true edges without a match', true,
      () => ({ color: '#ff9900', weight: 6, opacity: 0.75 }), 'unmatched ground-truth edge'],
    ['unmatched_map', 'wrong or extra: map edges without a match', true,
      () => ({ color: '#ff2020', weight: 6, opacity: 0.75 }), 'unmatched map edge'],
  ];

  const map = L.map('map', { preferCanvas: true, maxZoom: 23, zoomSnap: 0.5 });
  state.map = map;
  const renderer = L.canvas({ tolerance: 6, padding: 0.3 });
  map.fitBounds(D.bounds, { padding: [10, 10] });

  // data.js's coordinates: integers of 1e-7 deg, the first point and then steps (viewer.cpp LayerWriter).
  function latlngs(c) {
    const n = c.length / 2, out = new Array(n);
    let lat = 0, lon = 0;
    for (let i = 0; i < n; ++i) {
      lat += c[2 * i];
      lon += c[2 * i + 1];
      out[i] = new L.LatLng(lat * 1e-7, lon * 1e-7);
    }
    return out;
  }
  // An arrowhead (1.5 m, half-angle 28 deg) at the middle of a lanelet's centre line, in its direction.
  function withArrow(ll) {
    const k = Math.max(1, Math.floor(ll.length / 2));
    const a = ll[k - 1], b = ll[k];
    const cos = Math.cos((b.lat * Math.PI) / 180);
    const dx = (b.lng - a.lng) * cos * 111320, dy = (b.lat - a.lat) * 110574;
    if (Math.hypot(dx, dy) < 1e-6) return ll;
    const tip = new L.LatLng((a.lat + b.lat) / 2, (a.lng + b.lng) / 2);
    const head = (s) => {
      const ang = Math.atan2(dy, dx) + Math.PI + s * 0.49;
      return new L.LatLng(tip.lat + (1.5 * Math.sin(ang)) / 110574, tip.lng + (1.5 * Math.cos(ang)) / (cos * 111320));
    };
    return [ll, [head(1), tip, head(-1)]];
  }
  function popup(title, p) {
    let rows = '';
    for (const [k, v] of Object.entries(p)) {
      const shown = Array.isArray(v) ? (v.length ? v.join(', ') : '-') : v === '' ? '-' : fmt(v, 3);
      rows += '<tr><td>' + esc(k) + '</td><td>' + esc(shown) + '</td></tr>';
    }
    return '<b>' + esc(title) + '</b><table>' + rows + '</table>';
  }

  // A layer that starts off is built when it is first turned on (the tile footprints of a city are 10^4
  // polygons); one click handler per layer opens the popups (a popup object per line would cost memory).
  const overlays = {};
  for (const [key, label, on, style, title] of LAYERS) {
    const feats = D.layers[key];
    if (!feats) continue;
    const group = L.featureGroup();
    const fill = () => {
      for (const f of feats) {
        const ll = latlngs(f.c);
        const opts = Object.assign({ renderer, interactive: true }, style(f.p));
        const shape = key === 'tiles' ? L.polygon(ll, opts) : L.polyline(key === 'lanelets' ? withArrow(ll) : ll, opts);
        shape.sioProps = f.p;
        group.addLayer(shape);
      }
    };
    group.on('click', (e) => {
      L.popup({ maxWidth: 320 }).setLatLng(e.latlng).setContent(popup(title, e.layer.sioProps)).openOn(map);
    });
    state.layers[key] = group;
    const html = '<span data-layer="' + key + '">' + esc(label) + ' (' + feats.length + ')</span>';
    overlays[html] = group;
    if (on) {
      fill();
      group.addTo(map);
    } else {
      group.once('add', fill);
    }
  }

  state.phases_ms.layers_built = performance.now();
  const bases = {};
  if (D.base) {
    const have = new Set(D.base.tiles);
    const Tiles = L.TileLayer.extend({
      // Only tiles that were written are asked for: a missing file would be a console error.
      createTile(coords, done) {
        if (!have.has(coords.z + '/' + coords.x + '/' + coords.y)) {
          const empty = document.createElement('div');
          L.Util.requestAnimFrame(() => done(null, empty));
          return empty;
        }
        return L.TileLayer.prototype.createTile.call(this, coords, done);
      },
    });
    const base = new Tiles('viewer/tiles/{z}/{x}/{y}.jpg', {
      minNativeZoom: D.base.min_zoom, maxNativeZoom: D.base.max_zoom, maxZoom: 23,
      attribution: 'imagery: the run\'s --imagery',
    });
    base.on('load', () => { state.tiles_loaded = true; });
    base.addTo(map);
    bases['<span data-layer="imagery">imagery</span>'] = base;
    state.layers.imagery = base;
  }
  L.control.layers(bases, overlays, { collapsed: false }).addTo(map);
  L.control.scale({ imperial: false }).addTo(map);

  legend();
  summary();
  metrics();

  // How many features of each layer are on the canvas now (the test compares them with the map's files).
  state.drawnCounts = function () {
    const out = {};
    for (const [key, group] of Object.entries(state.layers)) {
      if (!group.eachLayer) continue;
      let n = 0;
      if (map.hasLayer(group))
        group.eachLayer((l) => { if (l._renderer && l._renderer._layers[L.stamp(l)] === l && l._parts) n++; });
      out[key] = n;
    }
    return out;
  };
  requestAnimationFrame(() => requestAnimationFrame(() => {
    state.drawn = true;
    state.drawn_ms = performance.now();
    performance.mark('drawn');
    document.body.dataset.drawn = 'true';
  }));

  function legend() {
    const items = [['#ffffff', 'white solid'], ['#ff78ff', 'white broken'], ['#ffd200', 'yellow'],
      ['#44d444', 'lanelet centre line'], ['#00dcff', 'ground truth'], ['#ff9900', 'missed (truth, no match)'],
      ['#ff2020', 'wrong or extra (map, no match)'], ['#9a9a9a', 'OSM road'], ['#4a90e2', 'tile footprint']];
    document.getElementById('legend').innerHTML = items
      .map(([c, t]) => '<div><span class="swatch" style="background:' + c + ';border:1px solid #777"></span>' + esc(t) + '</div>')
      .join('');
  }
  function table(el, rows) {
    el.innerHTML = rows.map(([k, v]) => '<tr><td>' + esc(k) + '</td><td class="num">' + esc(v) + '</td></tr>').join('');
  }
  function summary() {
    const s = D.summary;
    table(document.getElementById('summary'), [
      ['roads', s.roads], ['tiles', s.tiles + ' (' + s.tiles_without_imagery + ' without imagery)'],
      ['lane lines', s.lanes + ' (' + fmt(s.lane_length_m / 1000, 2) + ' km)'], ['lanelets', s.lanelets],
      ['lane images', s.lane_source]]);
  }
  function metrics() {
    const el = document.getElementById('metrics');
    if (!D.metrics || !D.metrics.map) {
      el.innerHTML = '<h2>Metrics</h2><p class="hint">No ground truth was given: no metrics.</p>';
      return;
    }
    const m = D.metrics.map, p = (m.precision && m.precision.total) || {};
    const rows = [['C_m (coverage)', fmt(m.coverage_pct, 2) + ' %']];
    for (const a of m.accuracy || []) rows.push(['A_m(' + a.theta_m + ' m)', fmt(a.accuracy_pct, 2) + ' %']);
    rows.push(['D_v (mean vertex distance)', fmt(m.mean_vertex_distance_m, 3) + ' m'],
      ['edge precision', fmt(m.edge_precision_pct, 2) + ' %'], ['length ratio', fmt(p.length_ratio, 3)],
      ['fragmentation', fmt(p.fragmentation, 3)],
      ['edges: map / truth / matched', m.constructed_edges + ' / ' + m.ground_truth_edges + ' / ' + m.matched]);
    const ls = D.metrics.lanelets;
    if (ls) {
      rows.push(['true lanes matched by a lanelet', ls.matched_lanes + ' / ' + ls.true_lanes],
        ['true successor pairs reproduced', ls.pairs_found + ' / ' + ls.true_pairs],
        ['true routes also routable', ls.routes_found + ' / ' + ls.routes]);
    }
    el.innerHTML = '<h2>Metrics against the ground truth</h2><table id="metrics-table"></table>' +
      (D.am_curve ? '<img id="am-curve" alt="A_m versus threshold" src="' + esc(D.am_curve) + '">' : '');
    table(document.getElementById('metrics-table'), rows);
  }
})();
