#!/usr/bin/env python3
"""Browser tests of viewer.html (issue 15), in headless Chromium over the DevTools protocol.

    viewer_browser_test.py CASE --exe UAVRHC --source SRC --dir COMPARE_OUT

COMPARE_OUT holds `uavrhc compare scenes/paper_scene_one.json` output (the ctest fixture
writes it). CASE is one of:
  offline     the page loads from disk with the network off: no console error, no exception,
              no failed request, no request but the page itself, no external resource
  screenshot  a screenshot shows the scene: not blank; the building colour where the camera
              (as the page reports it) projects a building's roof, a path's colour where it
              projects the path (projections computed here, occlusion by the boxes checked)
  marker      the test hook sets the time; each marker equals the trajectory.csv parabola
              p + v t + a t^2 / 2 at that time (1 cm), at samples and between them
  legend      a real click on a legend entry hides its path (its pixels change), a second
              click shows it again
  cli         (no browser) `uavrhc view` writes the same bytes twice, `--no-viewer` writes
              none, a bad trajectory file is exit 2 with nothing written
  names       a scene name, scene-file stem, --title and trajectory folder named `<!--<script>`
              (and other markup): the page still starts (issue 34: "<!--" in the embedded JSON
              made the parser pair a later "<script" with its end tag), and shows them as text
Exit 77 (ctest: skipped) when Chromium is absent.
"""

import argparse
import csv
import json
import math
import os
import pathlib
import subprocess
import sys
import tempfile

SKIP = 77
WIDTH, HEIGHT = 1100, 800


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def check(cond, msg):
    if not cond:
        fail(msg)


# ---- Independent references: trajectories, boxes, the camera ----------------------------

def read_trajectory(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    check(rows and list(rows[0].keys())[:5] == ["k", "t", "x", "y", "z"], f"{path}: bad header")
    out = []
    for r in rows:
        out.append({"k": int(r["k"]), "t": float(r["t"]),
                    "p": [float(r["x"]), float(r["y"]), float(r["z"])],
                    "v": [float(r["vx"]), float(r["vy"]), float(r["vz"])],
                    "a": [float(r["ax"]), float(r["ay"]), float(r["az"])]})
    return out


def position_at(samples, t):
    """The flown parabola at time t (clamped to the trajectory's ends)."""
    if t <= samples[0]["t"]:
        return samples[0]["p"], samples[0]["k"]
    if t >= samples[-1]["t"]:
        return samples[-1]["p"], samples[-1]["k"]
    for i in range(len(samples) - 1):
        if samples[i]["t"] <= t < samples[i + 1]["t"]:
            s, tau = samples[i], t - samples[i]["t"]
            return [s["p"][j] + s["v"][j] * tau + 0.5 * s["a"][j] * tau * tau for j in range(3)], s["k"]
    raise AssertionError("unreachable")


def flown_points(samples, sub=8):
    pts = []
    for i in range(len(samples) - 1):
        dt = samples[i + 1]["t"] - samples[i]["t"]
        for j in range(sub):
            pts.append(position_at(samples, samples[i]["t"] + dt * j / sub)[0])
    pts.append(samples[-1]["p"])
    return pts


def compare_paths(out_dir):
    """(label folder, samples) in the order compare writes them (table.csv's rows)."""
    with open(os.path.join(out_dir, "table.csv")) as f:
        rows = list(csv.DictReader(f))
    paths = []
    for r in rows:
        folder = f"fixed_N{r['horizon']}" if r["strategy"] == "fixed" else r["strategy"]
        paths.append((folder, read_trajectory(os.path.join(out_dir, folder, "trajectory.csv"))))
    return paths


def sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def unit(a):
    n = math.sqrt(dot(a, a))
    return [a[0] / n, a[1] / n, a[2] / n]


class Projector:
    """World point -> page pixel, from the camera parameters the page reports (three.js
    conventions: the camera looks along -z of the frame z = eye - target, x = up x z)."""

    def __init__(self, cam):
        self.cam = cam
        self.eye = cam["position"]
        z = unit(sub(cam["position"], cam["target"]))
        x = unit(cross(cam["up"], z))
        self.axes = (x, cross(z, x), z)

    def camera_coords(self, p):
        d = sub(p, self.eye)
        return [dot(d, a) for a in self.axes]

    def __call__(self, p):
        c = self.cam
        xc, yc, zc = self.camera_coords(p)
        if c["type"] == "perspective":
            f = c["zoom"] / math.tan(math.radians(c["fov"]) / 2)
            nx, ny = f / c["aspect"] * xc / -zc, f * yc / -zc
        else:
            cx, cy = (c["left"] + c["right"]) / 2, (c["top"] + c["bottom"]) / 2
            hx, hy = (c["right"] - c["left"]) / (2 * c["zoom"]), (c["top"] - c["bottom"]) / (2 * c["zoom"])
            nx, ny = (xc - cx) / hx, (yc - cy) / hy
        left, top, w, h = c["canvas"]
        return left + (nx + 1) / 2 * w, top + (1 - ny) / 2 * h


def segment_hits_box(a, b, lo, hi, t0=1e-6, t1=1 - 1e-6):
    """Whether the segment a->b passes through the open box (lo, hi) (slab test)."""
    for i in range(3):
        d = b[i] - a[i]
        if abs(d) < 1e-12:
            if a[i] <= lo[i] or a[i] >= hi[i]:
                return False
            continue
        u0, u1 = (lo[i] - a[i]) / d, (hi[i] - a[i]) / d
        if u0 > u1:
            u0, u1 = u1, u0
        t0, t1 = max(t0, u0), min(t1, u1)
        if t0 >= t1:
            return False
    return True


def raw_boxes(args):
    out = subprocess.run([args.exe, "boxes", args.scene, "--json"], check=True,
                         capture_output=True, text=True).stdout
    return [(b["raw"]["min"], b["raw"]["max"]) for b in json.loads(out)["boxes"]]


def in_rects(x, y, rects, margin=6):
    return any(r[0] - margin <= x <= r[2] + margin and r[1] - margin <= y <= r[3] + margin
               for r in rects)


def near_polyline(px, py, pts2d, radius):
    for (ax, ay), (bx, by) in zip(pts2d, pts2d[1:]):
        dx, dy = bx - ax, by - ay
        L = dx * dx + dy * dy
        u = 0 if L == 0 else max(0, min(1, ((px - ax) * dx + (py - ay) * dy) / L))
        if math.hypot(ax + u * dx - px, ay + u * dy - py) < radius:
            return True
    return False


# ---- Browser set-up ----------------------------------------------------------------------

def open_viewer(args):
    sys.path.insert(0, os.path.join(args.source, "scripts"))
    import chromium_cdp
    chromium = chromium_cdp.find_chromium()
    if chromium is None:
        print("SKIPPED: chromium not found (Debian package chromium; scripts/install-deps.sh)")
        sys.exit(SKIP)
    browser = chromium_cdp.Browser(chromium, WIDTH, HEIGHT)
    url = "file://" + os.path.abspath(os.path.join(args.dir, "viewer.html"))
    page = browser.open(url)
    state = page.wait_ready()
    check(state is True, f"viewer not ready: {state}; problems: {page.problems}")
    return browser, page


def settle(page):
    page.evaluate("new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")


def close_clean(browser, page):
    settle(page)
    problems = list(page.problems)
    browser.close()
    check(not problems, "the page reported problems:\n  " + "\n  ".join(problems))


class Shot:
    def __init__(self, page):
        self.w, self.h, self.rows = page.screenshot()

    def at(self, x, y):
        return self.rows[int(y)][int(x)]

    def near(self, x, y, r=1):
        """Pixels within r of (x, y)."""
        out = []
        for yy in range(int(y) - r, int(y) + r + 1):
            for xx in range(int(x) - r, int(x) + r + 1):
                if 0 <= xx < self.w and 0 <= yy < self.h:
                    out.append(self.rows[yy][xx])
        return out


# The PNG figures' palette (render/scene_view.cpp, path_palette(): Okabe & Ito without yellow,
# then dark extras): path i of a comparison must be drawn in colour i.
PALETTE = [(0.000, 0.447, 0.698), (0.835, 0.369, 0.000), (0.000, 0.620, 0.451),
           (0.800, 0.475, 0.655), (0.902, 0.624, 0.000), (0.337, 0.706, 0.914),
           (0.150, 0.150, 0.150), (0.550, 0.340, 0.160), (0.580, 0.404, 0.741)]


def path_colour(page, i):
    """Path i's colour in 8 bits, from the palette; its legend swatch must show the same."""
    ref = tuple(round(255 * v) for v in PALETTE[i])
    c = page.evaluate(f"getComputedStyle(document.querySelectorAll('#legend .swatch')[{i}])"
                      ".backgroundColor")
    swatch = tuple(int(v) for v in c.strip("rgb()").split(","))
    check(close_to(swatch, ref, 1), f"legend swatch {i} is {swatch}, the palette says {ref}")
    return ref


def show_only(page, n, index):
    """Shows only path `index` (None: all of them) through the page's hook, then renders."""
    page.evaluate(f"(v => {{ for (let j = 0; j < {n}; ++j) v.setPathVisible(j, "
                  f"{'true' if index is None else f'j === {index}'}); v.render(); }})"
                  "(window.uavrhcViewer)")


def clip_near(page, x, y, r=1):
    """The pixels within r of (x, y), from a screenshot of just that square."""
    x0, y0 = int(x) - r, int(y) - r
    _, _, rows = page.screenshot(clip=(x0, y0, 2 * r + 1, 2 * r + 1))
    return [px for row in rows for px in row]


def close_to(px, ref, tol):
    return all(abs(a - b) <= tol for a, b in zip(px, ref))


def visible_path_points(proj, paths, index, boxes, rects, shown, limit=4):
    """Sample points of path `index` whose pixel must show its colour: inside the canvas, off the
    panels, not behind a box, no other shown path, start, goal or marker within 10 px on
    screen."""
    folder, samples = paths[index]
    others = [[proj(p) for p in flown_points(s)] for j, (_, s) in enumerate(paths)
              if j != index and j in shown]
    eye = proj.eye
    blockers = [proj(samples[0]["p"])] + [proj(s[0]["p"]) for _, s in paths] + [proj(s[-1]["p"]) for _, s in paths]
    out = []
    for s in samples[1:-1]:
        p = s["p"]
        if proj.camera_coords(p)[2] >= 0:
            continue
        x, y = proj(p)
        if not (10 <= x < WIDTH - 10 and 10 <= y < HEIGHT - 10) or in_rects(x, y, rects):
            continue
        if any(segment_hits_box(eye, p, lo, hi) for lo, hi in boxes):
            continue
        if any(math.hypot(x - bx, y - by) < 16 for bx, by in blockers):
            continue
        if any(near_polyline(x, y, o, 10) for o in others):
            continue
        out.append((x, y, s["k"]))
    step = max(1, len(out) // limit)
    return out[::step][:limit]


# ---- Cases -------------------------------------------------------------------------------

def case_offline(args):
    browser, page = open_viewer(args)
    external = page.evaluate("Array.from(document.querySelectorAll('[src],[href]'))"
                             ".map(e => e.getAttribute('src') || e.getAttribute('href'))")
    check(external == [], f"elements that reference resources: {external}")
    first = page.evaluate("window.uavrhcViewer.firstFrameMs")
    check(first is not None and first > 0, "no first frame recorded")
    n = page.evaluate("window.uavrhcViewer.paths")
    check(n == len(compare_paths(args.dir)), f"page shows {n} paths, table.csv has "
          f"{len(compare_paths(args.dir))}")
    check(page.requests == [page.url], f"requests: {page.requests}")
    # Every view looks along the PNG figures' direction (render/scene_view.cpp), with the
    # camera the PNGs use: perspective iso, orthographic top, front and side.
    views = {"top": ((0, 0, -1), "orthographic"), "front": ((0, 1, 0), "orthographic"),
             "side": ((-1, 0, 0), "orthographic"), "iso": (unit([0.55, 1.0, -0.78]), "perspective")}
    for v, (forward, kind) in views.items():
        cam = page.evaluate(f"window.uavrhcViewer.setView('{v}'); window.uavrhcViewer.camera()")
        look = unit(sub(cam["target"], cam["position"]))
        check(cam["type"] == kind and dot(look, forward) > 0.9999,
              f"view {v}: a {cam['type']} camera looking along {look}, expected {kind} {forward}")
    page.evaluate("window.uavrhcViewer.setFollow(0); window.uavrhcViewer.setPlaying(true)")
    settle(page)
    page.evaluate("document.getElementById('boxes').click(); document.getElementById('grid').click();"
                  "document.getElementById('translucent').click()")
    settle(page)
    t = page.evaluate("window.uavrhcViewer.time()")
    check(t > 0, f"playing did not advance the time ({t})")
    print(f"offline: loaded with {len(page.requests)} request (the page), first frame at "
          f"{first:.0f} ms, {n} paths, time advanced to {t:.2f} s while playing")
    close_clean(browser, page)


def case_screenshot(args):
    paths = compare_paths(args.dir)
    boxes = raw_boxes(args)
    data = json.load(open(os.path.join(args.dir, "fixed_N8", "summary.json")))
    check(data["scene"], "summary.json without scene")
    browser, page = open_viewer(args)
    # Opaque buildings; the grid, axes and their labels off (labels are drawn over everything,
    # they could cover a point under test).
    page.evaluate("window.uavrhcViewer.setTranslucent(false); document.getElementById('grid').click();"
                  "window.uavrhcViewer.render()")
    settle(page)
    cam = page.evaluate("window.uavrhcViewer.camera()")
    rects = page.evaluate("window.uavrhcViewer.panels()")
    proj = Projector(cam)
    shot = Shot(page)
    check((shot.w, shot.h) == (WIDTH, HEIGHT), f"screenshot {shot.w}x{shot.h}")

    # Not blank: many colours, a good part of the canvas not background.
    sample = [shot.at(x, y) for y in range(0, HEIGHT, 8) for x in range(0, WIDTH, 8)]
    colours = len(set(sample))
    non_white = sum(1 for p in sample if p != (255, 255, 255)) / len(sample)
    check(colours > 40 and non_white > 0.15,
          f"blank canvas? {colours} colours, {non_white:.0%} non-background")

    # Building colour at the roof centres the camera sees: (0.74, 0.78, 0.85) times a light
    # intensity, so the ratios r/b and g/b are the base colour's.
    all_paths2d = [[proj(p) for p in flown_points(s)] for _, s in paths]
    markers = [proj(s[0]["p"]) for _, s in paths] + [proj(s[-1]["p"]) for _, s in paths]
    roofs = 0
    for lo, hi in boxes:
        p = [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, hi[2]]
        x, y = proj(p)
        if not (0 <= x < WIDTH and 0 <= y < HEIGHT) or in_rects(x, y, rects):
            continue
        if any(segment_hits_box(proj.eye, p, blo, bhi) for blo, bhi in boxes):
            continue
        if any(near_polyline(x, y, q, 12) for q in all_paths2d) or \
                any(math.hypot(x - mx, y - my) < 20 for mx, my in markers):
            continue
        r, g, b = shot.at(x, y)
        check(b > 60 and abs(r / b - 0.74 / 0.85) < 0.035 and abs(g / b - 0.78 / 0.85) < 0.035,
              f"roof centre {p} at pixel ({x:.1f}, {y:.1f}) is {(r, g, b)}, not the building colour")
        roofs += 1
    check(roofs >= 2, f"only {roofs} roof centres were visible to check")

    # A path's colour where the camera projects a sample of it (unlit, exact colour). Several
    # strategies fly the same path (N = 8, fuel and adaptive here), so each path is checked
    # with the others hidden, on small clips of the page around its samples.
    checked_paths = 0
    for i in range(len(paths)):
        pts = visible_path_points(proj, paths, i, boxes, rects, shown={i})
        if not pts:
            continue
        ref = path_colour(page, i)
        show_only(page, len(paths), i)
        for x, y, k in pts:
            near = clip_near(page, x, y)
            check(any(close_to(px, ref, 10) for px in near),
                  f"path {paths[i][0]} sample k = {k} at pixel ({x:.1f}, {y:.1f}): "
                  f"{near}, expected its colour {ref}")
        checked_paths += 1
    show_only(page, len(paths), None)
    check(checked_paths >= 3, f"only {checked_paths} paths had visible samples to check")
    print(f"screenshot: {colours} colours, {non_white:.0%} drawn; {roofs} roofs show the building "
          f"colour; {checked_paths} paths show their colour at their projected samples")
    close_clean(browser, page)


def case_marker(args):
    paths = compare_paths(args.dir)
    browser, page = open_viewer(args)
    compared = between = 0
    worst = 0.0
    for i, (folder, samples) in enumerate(paths):
        dt = samples[1]["t"] - samples[0]["t"]
        times = [0.0]
        for s in samples[:: max(1, len(samples) // 6)]:
            times += [s["t"], s["t"] + 0.37 * dt, s["t"] + 0.81 * dt]
        times.append(samples[-1]["t"] + 2.5)  # after arrival: stays at the last sample
        for t in times:
            got, step, end = page.evaluate(
                f"(v => {{ v.setTime({t!r}); return [v.markerPosition({i}), v.markerStep({i}), "
                f"v.endTime]; }})(window.uavrhcViewer)")
            want, k = position_at(samples, min(t, end))
            err = max(abs(a - b) for a, b in zip(got, want))
            worst = max(worst, err)
            check(err <= 0.01, f"{folder} at t = {t}: marker {got}, trajectory.csv gives {want}")
            check(step == k, f"{folder} at t = {t}: step shown {step}, expected {k}")
            compared += 1
            if all(abs(t - s["t"]) > 1e-9 for s in samples) and t < samples[-1]["t"]:
                between += 1
    # "Follow": the camera's target stays on the followed marker as time moves.
    for i in (0, len(paths) - 1):
        page.evaluate(f"window.uavrhcViewer.setFollow({i})")
        for t in (1.25, 4.5, 7.75):
            target, marker = page.evaluate(f"(v => {{ v.setTime({t}); return [v.camera().target, "
                                           f"v.markerPosition({i})]; }})(window.uavrhcViewer)")
            check(max(abs(a - b) for a, b in zip(target, marker)) < 1e-6,
                  f"following path {i} at t = {t}: camera target {target}, marker {marker}")
    page.evaluate("window.uavrhcViewer.setFollow(-1)")
    slider = page.evaluate("window.uavrhcViewer.setTime(3.3); document.getElementById('time').value")
    check(abs(float(slider) - 3.3) < 0.01, f"slider shows {slider} after setTime(3.3)")
    check(compared > 60 and between > 30, f"only {compared} comparisons ({between} between samples)")
    print(f"marker: {compared} positions over {len(paths)} paths ({between} between samples), "
          f"largest error {worst:.2e} m")
    close_clean(browser, page)


def case_legend(args):
    paths = compare_paths(args.dir)
    boxes = raw_boxes(args)
    browser, page = open_viewer(args)
    page.evaluate("window.uavrhcViewer.setTranslucent(false); document.getElementById('grid').click()")
    settle(page)
    proj = Projector(page.evaluate("window.uavrhcViewer.camera()"))
    rects = page.evaluate("window.uavrhcViewer.panels()")
    # Paths that coincide (several strategies fly the same one) would hide the effect: the
    # others are hidden through the hook, the click is a real mouse event on the entry.
    index, pts = None, []
    for i in range(len(paths)):
        pts = visible_path_points(proj, paths, i, boxes, rects, shown={i}, limit=6)
        if len(pts) >= 2:
            index = i
            break
    check(index is not None, "no path has two visible samples")
    ref = path_colour(page, index)
    show_only(page, len(paths), index)
    settle(page)
    overview = (0, 0, WIDTH, HEIGHT)

    def small_shot():  # the whole page at a quarter of its size, to count changed pixels
        _, _, rows = page.screenshot(clip=overview, scale=0.25)
        return rows

    before = small_shot()
    for x, y, _ in pts:
        check(any(close_to(px, ref, 10) for px in clip_near(page, x, y)),
              f"path {index} not drawn at ({x:.0f}, {y:.0f}) before the click")
    l, t, r, b = page.evaluate(f"window.uavrhcViewer.legendEntry({index})")
    page.click((l + r) / 2, (t + b) / 2)
    settle(page)
    check(page.evaluate(f"window.uavrhcViewer.pathVisible({index})") is False,
          "the click did not hide the path")
    for x, y, _ in pts:
        near = clip_near(page, x, y)
        check(not any(close_to(px, ref, 10) for px in near),
              f"path {index} still drawn at ({x:.0f}, {y:.0f}) after the click: {near}")
    hidden = small_shot()
    changed = sum(1 for a, b in zip(before, hidden) for p, q in zip(a, b) if p != q)
    check(changed > 30, f"only {changed} pixels of the quarter-size page changed")
    page.click((l + r) / 2, (t + b) / 2)
    settle(page)
    check(page.evaluate(f"window.uavrhcViewer.pathVisible({index})") is True,
          "the second click did not show the path")
    for x, y, _ in pts:
        check(any(close_to(px, ref, 10) for px in clip_near(page, x, y)),
              f"path {index} not drawn again at ({x:.0f}, {y:.0f}) after the second click")
    print(f"legend: clicking '{paths[index][0]}' hid it ({changed} pixels of the quarter-size page changed, "
          f"{len(pts)} of its samples checked) and a second click showed it again")
    close_clean(browser, page)


def case_cli(args):
    tmp = tempfile.mkdtemp(prefix="uavrhc_view_")
    traj = [os.path.join(args.dir, f, "trajectory.csv") for f in ("full", "adaptive")]
    outs = []
    for n in range(2):
        out = os.path.join(tmp, f"v{n}.html")
        r = subprocess.run([args.exe, "view", args.scene] + traj + ["--out", out],
                           capture_output=True, text=True)
        check(r.returncode == 0, f"view exit {r.returncode}: {r.stderr}")
        outs.append(open(out, "rb").read())
    check(outs[0] == outs[1], "uavrhc view wrote different bytes for the same input")
    check(len(outs[0]) > 800_000, f"viewer only {len(outs[0])} bytes: three.js not inlined?")
    check(b'"label":"full"' in outs[0] and b'"label":"adaptive"' in outs[0],
          "labels are not the trajectories' folder names")
    # The compare output carries the same file format; a bad trajectory file writes nothing.
    bad = os.path.join(tmp, "bad.csv")
    with open(bad, "w") as f:
        f.write("k,t,x\n0,0,1\n")
    out = os.path.join(tmp, "bad.html")
    r = subprocess.run([args.exe, "view", args.scene, bad, "--out", out], capture_output=True,
                       text=True)
    check(r.returncode == 2 and "bad.csv" in r.stderr, f"bad input: exit {r.returncode}, {r.stderr}")
    check(not os.path.exists(out), "a viewer was written for bad input")
    run_dir = os.path.join(tmp, "run")
    r = subprocess.run([args.exe, "run", args.scene, "--strategy", "full", "--no-render",
                        "--no-viewer", "--quiet", "--out", run_dir], capture_output=True, text=True)
    check(r.returncode == 0, f"run exit {r.returncode}: {r.stderr}")
    check(os.path.exists(os.path.join(run_dir, "trajectory.csv")) and
          not os.path.exists(os.path.join(run_dir, "viewer.html")), "--no-viewer wrote viewer.html")
    check(os.path.exists(os.path.join(args.dir, "viewer.html")), "compare wrote no viewer.html")
    print(f"cli: view deterministic ({len(outs[0])} bytes), bad input exit 2 with nothing "
          f"written, --no-viewer honoured")


def case_names(args):
    """Names that are HTML markup inside the page's script element: the viewer starts and shows
    them as text (title, legend), with no problem reported."""
    sys.path.insert(0, os.path.join(args.source, "scripts"))
    import chromium_cdp
    chromium = chromium_cdp.find_chromium()
    if chromium is None:
        print("SKIPPED: chromium not found (Debian package chromium; scripts/install-deps.sh)")
        sys.exit(SKIP)
    hostile = "<!--<script>"
    tmp = tempfile.mkdtemp(prefix="uavrhc_view_names_")
    scene = {"map": {"min": [0, 0, 0], "max": [100, 100, 50]},
             "buildings": [{"name": "</script><!--", "box": {"min": [45, 45, 0], "max": [55, 55, 30]}}],
             "start": {"position": [10, 50, 10]}, "goal": {"position": [90, 50, 10]}}
    scene_file = os.path.join(tmp, hostile + ".json")  # the scene's name is its stem
    with open(scene_file, "w") as f:
        json.dump(scene, f)
    run_dir = os.path.join(tmp, hostile)  # a trajectory folder: the path's label in `view`
    r = subprocess.run([args.exe, "run", scene_file, "--strategy", "fixed", "--horizon", "8",
                        "--no-render", "--quiet", "--out", run_dir], capture_output=True, text=True)
    check(r.returncode == 0, f"run exit {r.returncode}: {r.stderr}")
    title = hostile + " & -->"
    view = os.path.join(tmp, "view.html")
    r = subprocess.run([args.exe, "view", scene_file, os.path.join(run_dir, "trajectory.csv"),
                        "--title", title, "--out", view], capture_output=True, text=True)
    check(r.returncode == 0, f"view exit {r.returncode}: {r.stderr}")
    pages = [(os.path.join(run_dir, "viewer.html"), hostile + ": N = 8", "N = 8"),
             (view, title, hostile)]
    browser = chromium_cdp.Browser(chromium, WIDTH, HEIGHT)  # one browser, a tab a page
    try:
        for file, want_title, want_label in pages:
            page = browser.open(pathlib.Path(os.path.abspath(file)).as_uri())  # percent-encoded
            try:
                state = page.wait_ready(timeout=30)
            except chromium_cdp.CdpError as e:
                fail(f"{file}: the viewer never started ({e}); problems: {page.problems}")
            check(state is True, f"{file}: viewer not ready: {state}; problems: {page.problems}")
            shown = page.evaluate("[document.getElementById('title').textContent, document.title,"
                                  " document.getElementById('legend').textContent]")
            check(shown[0] == want_title and shown[1] == want_title,
                  f"{file}: title shown {shown[:2]!r}, expected {want_title!r}")
            check(want_label in shown[2], f"{file}: legend {shown[2]!r} does not show {want_label!r}")
            settle(page)
            check(not page.problems, f"{file}: the page reported problems:\n  " +
                  "\n  ".join(page.problems))
            html = open(file, encoding="utf-8").read()
            check(hostile not in html, f"{file}: '{hostile}' written into the page as markup")
    finally:
        browser.close()
    print(f"names: two viewers with '{hostile}' as scene name, stem, title and label started "
          "and show the names as text")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("case", choices=["offline", "screenshot", "marker", "legend", "cli", "names"])
    ap.add_argument("--exe", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("--dir", required=True)
    ap.add_argument("--scene", required=True)
    args = ap.parse_args()
    {"offline": case_offline, "screenshot": case_screenshot, "marker": case_marker,
     "legend": case_legend, "cli": case_cli, "names": case_names}[args.case](args)


if __name__ == "__main__":
    main()
