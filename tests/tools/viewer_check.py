#!/usr/bin/python3
"""Opens a run folder's viewer (DIR/index.html, tools/pipeline/viewer.h) in headless Chromium and drives it
through the DevTools protocol over --remote-debugging-pipe (the standard library only: no npm, no pip).

  viewer_check.py check RUN_DIR [--truth GT.geojson] [--screenshot OUT.png]
      Fails (exit 1) on any console error, uncaught exception or failed load; checks that the features on the
      canvas per layer equal the run's files (map.geojson, lanes.geojson, the ground truth's lane lines,
      metrics.json's unmatched edges, run.json's roads and tiles); turns a layer off and on through its checkbox;
      clicks a lane line and reads its popup; writes a screenshot.
  viewer_check.py time RUN_DIR [--runs N]
      Prints the page's own "drawn" mark (ms since navigation) of N fresh loads.
  viewer_check.py shot RUN_DIR --screenshot OUT.png [--view LAT,LON,ZOOM] [--size WxH]
      Only the screenshot (docs/img/viewer-town.png), of the whole map or of the given view.
Exit 77 when no Chromium is installed (tools/setup-debian.sh installs chromium-headless-shell).
"""
import argparse
import base64
import fcntl
import json
import os
import queue
import shutil
import subprocess
import sys
import tempfile
import threading
import time


def find_browser():
    for name in ("chromium-headless-shell", "chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    return None


class Browser:
    """One headless Chromium; commands and events as JSON messages separated by NUL on fds 3 (in) and 4 (out)."""

    def __init__(self, binary, profile, width=1280, height=800):
        to_chrome_r, self._to_chrome = os.pipe()
        self._from_chrome, from_chrome_w = os.pipe()
        # Above 10 so that the child's dup2 onto 3 and 4 cannot overwrite one of them.
        a = fcntl.fcntl(to_chrome_r, fcntl.F_DUPFD_CLOEXEC, 10)
        b = fcntl.fcntl(from_chrome_w, fcntl.F_DUPFD_CLOEXEC, 10)
        os.close(to_chrome_r)
        os.close(from_chrome_w)

        def child_fds():
            os.dup2(a, 3)
            os.dup2(b, 4)

        args = [binary, "--headless", "--remote-debugging-pipe", "--user-data-dir=" + profile, "--no-first-run",
                "--disable-gpu", "--hide-scrollbars", "--mute-audio", "--disable-extensions",
                "--window-size=%d,%d" % (width, height), "about:blank"]
        if os.geteuid() == 0:
            args.insert(1, "--no-sandbox")  # Chromium refuses to run as root with its sandbox
        self.proc = subprocess.Popen(args, preexec_fn=child_fds, close_fds=False, stdin=subprocess.DEVNULL,
                                     stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        os.close(a)
        os.close(b)
        self._next_id = 0
        self._messages = queue.Queue()
        self.events = []
        threading.Thread(target=self._reader, daemon=True).start()
        threading.Thread(target=self._drain_stderr, daemon=True).start()

    def _drain_stderr(self):
        for _ in self.proc.stderr:
            pass  # Chromium's own chatter (DBus, fontconfig) is not the page's; the page's errors come as events

    def _reader(self):
        buf = b""
        while True:
            chunk = os.read(self._from_chrome, 1 << 16)
            if not chunk:
                self._messages.put(None)
                return
            buf += chunk
            while b"\0" in buf:
                msg, buf = buf.split(b"\0", 1)
                self._messages.put(json.loads(msg))

    def send(self, method, params=None, session=None, timeout=30.0):
        self._next_id += 1
        msg = {"id": self._next_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self._to_chrome, json.dumps(msg).encode() + b"\0")
        deadline = time.time() + timeout
        while True:
            m = self._messages.get(timeout=max(0.1, deadline - time.time()))
            if m is None:
                raise RuntimeError("Chromium closed the pipe")
            if m.get("id") == self._next_id:
                if "error" in m:
                    raise RuntimeError("%s: %s" % (method, m["error"]))
                return m.get("result", {})
            if "method" in m:
                self.events.append(m)

    def pump(self, seconds):
        end = time.time() + seconds
        while time.time() < end:
            try:
                m = self._messages.get(timeout=max(0.01, end - time.time()))
            except queue.Empty:
                return
            if m is not None and "method" in m:
                self.events.append(m)

    def close(self):
        try:
            self.send("Browser.close", timeout=5)
        except Exception:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()


class Page:
    def __init__(self, browser):
        self.b = browser
        target = next(t for t in browser.send("Target.getTargets")["targetInfos"] if t["type"] == "page")
        self.s = browser.send("Target.attachToTarget", {"targetId": target["targetId"], "flatten": True})["sessionId"]
        for domain in ("Runtime", "Log", "Page"):
            browser.send(domain + ".enable", session=self.s)

    def js(self, expr, timeout=30.0):
        r = self.b.send("Runtime.evaluate", {"expression": expr, "returnByValue": True, "awaitPromise": True},
                        session=self.s, timeout=timeout)
        if "exceptionDetails" in r:
            raise RuntimeError("page script failed: %s: %s" % (expr[:80], r["exceptionDetails"].get("text")))
        return r["result"].get("value")

    def wait_for(self, expr, timeout):
        end = time.time() + timeout
        while time.time() < end:
            if self.js(expr):
                return True
            self.b.pump(0.05)
        return False

    def open(self, path):
        self.b.send("Page.navigate", {"url": "file://" + os.path.abspath(path)}, session=self.s)
        if not self.wait_for("!!(window.SIO_VIEWER && window.SIO_VIEWER.drawn)", 60):
            raise RuntimeError("the viewer never set its drawn mark")

    def click(self, x, y):
        for kind in ("mousePressed", "mouseReleased"):
            self.b.send("Input.dispatchMouseEvent", {"type": kind, "x": x, "y": y, "button": "left", "clickCount": 1},
                        session=self.s)

    def errors(self):
        out = []
        for e in self.b.events:
            m, p = e["method"], e.get("params", {})
            if m == "Runtime.exceptionThrown":
                d = p["exceptionDetails"]
                out.append("exception: %s %s" % (d.get("text"), (d.get("exception") or {}).get("description", "")))
            elif m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                out.append("console.%s: %s" % (p["type"], " ".join(str(a.get("value", a.get("description")))
                                                                    for a in p.get("args", []))))
            elif m == "Log.entryAdded" and p["entry"].get("level") == "error":
                out.append("log: %s %s" % (p["entry"].get("text"), p["entry"].get("url", "")))
        return out


def expected_counts(run, truth):
    def load(name):
        with open(os.path.join(run, name)) as f:
            return json.load(f)

    exp = {"lines": len(load("map.geojson")["features"]), "lanelets": len(load("lanes.geojson")["features"])}
    result = load("run.json")["result"]
    exp["roads"], exp["tiles"] = result["roads"], result["tiles"]
    if truth:
        with open(truth) as f:
            gt = json.load(f)
        n = 0
        for feat in gt["features"]:
            g, p = feat.get("geometry") or {}, feat.get("properties") or {}
            parts = [g["coordinates"]] if g.get("type") == "LineString" else g.get("coordinates", [])
            if p.get("class") is not None:
                n += sum(1 for part in parts if len(part) >= 2)
        exp["truth"] = n
        m = load("metrics.json")["map"]
        exp["unmatched_map"] = m["constructed_edges"] - m["matched"]
        exp["unmatched_truth"] = m["ground_truth_edges"] - m["matched"]
    return exp


def checkbox(key):
    return "document.querySelector('span[data-layer=\"%s\"]').closest('label').querySelector('input')" % key


def check(page, run, truth, shot):
    problems = []
    if page.js("!!window.SIO_VIEWER_DATA.base"):
        if not page.wait_for("window.SIO_VIEWER.tiles_loaded === true", 30):
            problems.append("the imagery tiles never finished loading")
    page.b.pump(0.3)
    if shot:
        png = base64.b64decode(page.b.send("Page.captureScreenshot", {"format": "png"}, session=page.s)["data"])
        with open(shot, "wb") as f:
            f.write(png)
    # Every layer on (the roads and tiles start off: their checkboxes turn them on), then counted.
    exp = expected_counts(run, truth)
    for key in exp:
        if not page.js(checkbox(key) + ".checked"):
            page.js(checkbox(key) + ".click()")
    page.b.pump(0.2)
    drawn = page.js("window.SIO_VIEWER.drawnCounts()")
    for key, n in exp.items():
        print("%-16s drawn %6s, in the run's files %6d" % (key, drawn.get(key), n))
        if drawn.get(key) != n:
            problems.append("layer %s: %s features drawn, the run has %d" % (key, drawn.get(key), n))
    # A toggle: the ground truth (or the lanelets) off through its checkbox, then on again.
    key = "truth" if truth else "lanelets"
    page.js(checkbox(key) + ".click()")
    off = page.js("[window.SIO_VIEWER.map.hasLayer(window.SIO_VIEWER.layers.%s), window.SIO_VIEWER.drawnCounts().%s]" % (key, key))
    page.js(checkbox(key) + ".click()")
    on = page.js("window.SIO_VIEWER.drawnCounts().%s" % key)
    if off != [False, 0] or on != exp[key]:
        problems.append("toggling %s: off gave %s, on again %s features" % (key, off, on))
    # A popup: every other layer off, the view on a lane line's middle vertex, a real click there.
    for other in exp:
        if other != "lines":
            page.js(checkbox(other) + ".click()")
    xy = page.js("""(() => { const v = window.SIO_VIEWER, l = v.layers.lines.getLayers()[0], ll = l.getLatLngs();
        const p = ll[Math.floor(ll.length / 2)]; v.map.setView(p, 20, {animate: false});
        return new Promise(r => requestAnimationFrame(() => requestAnimationFrame(() => {
          const c = v.map.latLngToContainerPoint(p), box = v.map.getContainer().getBoundingClientRect();
          r([c.x + box.left, c.y + box.top]); }))); })()""")
    page.click(xy[0], xy[1])
    page.b.pump(0.3)
    text = page.js("(document.querySelector('.leaflet-popup-content') || {}).textContent || ''")
    print("popup: %s" % text[:120])
    if "lane line" not in text or "confidence" not in text:
        problems.append("clicking a lane line gave no popup with its properties (got %r)" % text[:80])
    return problems


def shot(page, view, path):
    if view:
        lat, lon, zoom = (float(v) for v in view.split(","))
        page.js("window.SIO_VIEWER.tiles_loaded = false; window.SIO_VIEWER.map.setView([%f, %f], %f, {animate: false}); 0"
                % (lat, lon, zoom))
    if page.js("!!window.SIO_VIEWER_DATA.base") and not page.wait_for("window.SIO_VIEWER.tiles_loaded === true", 30):
        return ["the imagery tiles never finished loading"]
    page.b.pump(0.5)
    with open(path, "wb") as f:
        f.write(base64.b64decode(page.b.send("Page.captureScreenshot", {"format": "png"}, session=page.s)["data"]))
    return []


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("mode", choices=["check", "time", "shot"])
    ap.add_argument("run")
    ap.add_argument("--truth")
    ap.add_argument("--screenshot")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--view")
    ap.add_argument("--size", default="1280x800")
    a = ap.parse_args()
    binary = find_browser()
    if not binary:
        print("skipped: no chromium-headless-shell or chromium (tools/setup-debian.sh installs it)")
        return 77
    index = os.path.join(a.run, "index.html")
    if not os.path.isfile(index):
        print("FAIL %s: no index.html" % a.run)
        return 1
    with tempfile.TemporaryDirectory() as profile:
        if a.mode == "time":
            times = []
            for _ in range(a.runs):
                b = Browser(binary, tempfile.mkdtemp(dir=profile))
                try:
                    p = Page(b)
                    p.open(index)
                    times.append(p.js("window.SIO_VIEWER.drawn_ms"))
                    print("load: %s, drawn %.0f ms" % (p.js("JSON.stringify(window.SIO_VIEWER.phases_ms)"), times[-1]))
                    errs = p.errors()
                finally:
                    b.close()
                if errs:
                    print("FAIL page errors: %s" % errs)
                    return 1
            times.sort()
            print("drawn mark, ms (%d loads): min %.0f, median %.0f, max %.0f"
                  % (len(times), times[0], times[len(times) // 2], times[-1]))
            return 0
        width, height = (int(v) for v in a.size.split("x"))
        b = Browser(binary, profile, width, height)
        try:
            p = Page(b)
            p.open(index)
            print("drawn after %.0f ms" % p.js("window.SIO_VIEWER.drawn_ms"))
            if a.mode == "shot":
                problems = shot(p, a.view, a.screenshot)
            else:
                problems = check(p, a.run, a.truth, a.screenshot)
            b.pump(0.2)
            problems = p.errors() + problems
        finally:
            b.close()
    for pr in problems:
        print("FAIL " + pr)
    if not problems and a.mode == "check":
        print("ok   viewer: no console error, layers drawn as the run's files, toggle and popup work")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
