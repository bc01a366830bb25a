"""`envquad view` in headless Chromium: the page opens from file://, and what it draws is what
the rule says.

Chromium is Debian's `chromium` (.ci/consumers installs it), driven by playwright-core
(view_check.mjs) with software GL (SwiftShader). Two pages: the embedded map
(assets/rooitou_park_1k.hdr, a budget of K = 4 built by `envquad view` in-process) and a
synthetic sun map written here (a sun disc 35° above the horizon over a uniform sky and
ground, its budget rule built by `envquad build --lights 4 --residual sh2` and passed as RULE).
For each page:

1. The page loads from file:// with no console error and no page error; the first frame's
   time (performance.now() at the end of the first render, the page's own figure) is
   reported, not asserted.
2. The page's data are the rule's (synthetic page): directions in three.js's frame
   (envquad (x, y, z) -> (z, y, -x)), weights, the residual's SH; the probe the page builds for
   every k is the windowed residual plus the folded lights, c_j += w_l B_i Y_j(w_i), and
   Σ_{i<k} B_i + √(4π) c_0 is the map's ∫ L dω to 1e-12.
3. The shadow lies opposite the sun: with k = 1 (only the sun shadow-mapped), a sphere on the
   ground, the camera looking across the sun's azimuth, ground points on the line away from
   the sun inside the sphere's shadow are darker than points on the sun's side, and both
   match the rule's irradiance: lit E = B_sun cos θ_sun + E_probe(up), shadowed E = E_probe(up)
   (the page's linear tone mapping and fixed exposure undone from the read-back pixels).
4. Brightness follows k as the rule predicts: at ground points no light's shadow reaches, the
   read-back irradiance for each k = 1..K matches Σ_{i<k} B_i max(0, ω_i·up) + E_probe_k(up).
"""

import json
import math
import os
import pathlib
import subprocess
import time

import numpy as np

from _common import ASSET, HERE, NODE_MODULES, REC709, Checks, envquad, fmt, require, rule_lights, to_tool, work_dir

W = work_dir("view")
Y = [0.28209479177387814, 0.4886025119029199, 1.0925484305920792, 0.31539156525252005, 0.5462742152960396]
LOBE = [np.pi, 2 * np.pi / 3, np.pi / 4]
BAND = [0, 1, 1, 1, 2, 2, 2, 2, 2]
SUN_ELEVATION_DEG = 35.0
SUN_U = 0.3  # lat-long u of the synthetic sun (canonical frame)
STATE = {}


def sh_basis(d):
    x, y, z = d
    return np.array([Y[0], Y[1] * y, Y[1] * z, Y[1] * x, Y[2] * x * y, Y[2] * y * z, Y[3] * (3 * z * z - 1), Y[2] * x * z, Y[4] * (x * x - y * y)])


def canonical_dir(u, v):
    th, ph = np.pi * v, 2 * np.pi * u
    return np.stack([np.sin(ph) * np.sin(th), np.cos(th), -np.cos(ph) * np.sin(th)], axis=-1)


def write_sun_map(path, w=512, h=256):
    """Sky 0.3 (bluish) above the horizon, ground 0.08 below, a 2.5° sun disc of 3000 (warm)."""
    ys, xs = np.mgrid[0:h, 0:w]
    d = canonical_dir((xs + 0.5) / w, (ys + 0.5) / h)
    img = np.where((d[..., 1] > 0)[..., None], np.array([0.24, 0.3, 0.4]), np.array([0.09, 0.08, 0.07]))
    sun = canonical_dir(SUN_U, 0.5 - SUN_ELEVATION_DEG / 180)
    img[(d @ sun) > math.cos(math.radians(2.5))] = np.array([3000.0, 2800.0, 2400.0])
    with open(path, "wb") as f:
        f.write(f"PF\n{w} {h}\n-1.0\n".encode())
        f.write(img[::-1].astype("<f4").tobytes())  # PFM rows run bottom to top
    return sun


def page_check(page_dir, plan, name):
    plan_path = W / f"{name}.plan.json"
    plan_path.write_text(json.dumps(plan))
    shots = W / f"{name}-shots"
    shots.mkdir(exist_ok=True)
    p = subprocess.run(["node", str(HERE / "view_check.mjs"), str(page_dir), str(plan_path), str(shots)], capture_output=True, text=True,
                       env={**os.environ, "CONSUMERS_NODE_MODULES": NODE_MODULES}, timeout=600)
    require(p.returncode == 0, f"node view_check.mjs failed: {p.stderr.strip()[-3000:]}")
    return json.loads(p.stdout)


def srgb_decode(c):
    c = np.asarray(c, dtype=float) / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


class Page:
    """The page's data and the geometry view.js draws (restated: sphere r = 0.6 on the ground at
    the origin, camera at (4.6 sin a, 3.8, 4.6 cos a) looking at (0, 0.45, 0))."""

    def __init__(self, data):
        self.data = data
        self.d = np.array([l["direction_threejs"] for l in data["lights"]])
        self.b = np.array([l["weight_rgb"] for l in data["lights"]])
        self.win = np.array(data["residual"]["window"])
        self.res = np.array(data["residual"]["sh2_threejs_windowed"])
        self.gain = data["display"]["exposure"] * data["display"]["albedo"] / np.pi
        self.center, self.radius = np.array([0.0, 0.6, 0.0]), 0.6

    def probe(self, k):
        c = self.res.copy()
        for i in range(k, len(self.b)):
            c += np.outer(self.win[BAND] * sh_basis(self.d[i]), self.b[i])
        return c

    def probe_irradiance(self, k, n):
        yb = sh_basis(n)
        return sum(LOBE[BAND[j]] * yb[j] * self.probe(k)[j] for j in range(9))  # window already in

    def ground_irradiance(self, k, shadowed_by=()):
        up = np.array([0.0, 1.0, 0.0])
        e = self.probe_irradiance(k, up)
        for i in range(k):
            if i not in shadowed_by:
                e = e + self.b[i] * max(0.0, self.d[i] @ up)
        return e

    def camera(self, azimuth_deg):
        a = math.radians(azimuth_deg)
        return np.array([4.6 * math.sin(a), 3.8, 4.6 * math.cos(a)])

    def ray_misses(self, o, d, margin):
        d = d / np.linalg.norm(d)
        t = max(0.0, (self.center - o) @ d)
        return np.linalg.norm(o + t * d - self.center) > self.radius + margin

    def ray_hits(self, o, d, margin):
        d = d / np.linalg.norm(d)
        t = (self.center - o) @ d
        return t > 0 and np.linalg.norm(o + t * d - self.center) < self.radius - margin

    def visible(self, p, azimuth_deg):
        c = self.camera(azimuth_deg)
        seg = p - c
        t = np.clip((self.center - c) @ seg / (seg @ seg), 0, 1)
        return np.linalg.norm(c + t * seg - self.center) > self.radius + 0.1

    def measured_irradiance(self, srgb):
        return srgb_decode(srgb) / self.gain


def sun_azimuth(page):
    s = page.d[0]
    return math.degrees(math.atan2(s[0], s[2]))


def shadow_plan(page):
    """k = 1, camera across the sun's azimuth; points on the ground line through the sphere
    toward (lit) and away from (shadow) the sun."""
    s = page.d[0]
    sh = np.array([s[0], 0.0, s[2]]) / math.hypot(s[0], s[2])
    az = sun_azimuth(page) + 90.0
    lit, dark = [], []
    for r in np.arange(0.9, 2.6, 0.1):
        for sign, bucket in ((1, lit), (-1, dark)):
            p = sign * r * sh
            if not page.visible(p, az):
                continue
            if sign > 0 and page.ray_misses(p, s, 0.1):
                bucket.append(p)
            if sign < 0 and page.ray_hits(p, s, 0.15):
                bucket.append(p)
    return az, lit, dark


def open_check(name):
    out = STATE[name]
    errors = [m for m in out["console"] if m["type"] == "error"] + out["page_errors"]
    require(not errors, f"console errors: {errors[:5]}")
    warnings = [m for m in out["console"] if m["type"] == "warning"]
    STATE.setdefault("first_frames", []).append((name, out["first_frame_ms"]))
    return (f"first frame at {out['first_frame_ms']:.0f} ms (performance.now(); target <= 2000 ms, not asserted; three.js imported at {out['three_imported_ms']:.0f} ms), "
            f"{len(warnings)} console warnings, {out['renderer']}")


def build_pages():
    rooitou = W / "rooitou"
    envquad("view", ASSET, "-o", rooitou, "-q")
    sun_map = W / "sun.pfm"
    STATE["sun_dir"] = write_sun_map(sun_map)
    rule = W / "sun.rule.json"
    envquad("build", sun_map, "--lights", 4, "--residual", "sh2", "-o", rule, "-q")
    STATE["sun_rule"] = rule
    sun_page = W / "sun"
    envquad("view", sun_map, rule, "-o", sun_page, "-q")
    for name, d in (("rooitou", rooitou), ("sun", sun_page)):
        text = (d / "data.js").read_text()
        data = json.loads(text[text.index("{"):text.rindex(";")])
        page = Page(data)
        az, lit, dark = shadow_plan(page)
        steps = [{"mesh": "sphere", "azimuth": az, "k": 1, "points": [p.tolist() for p in lit + dark], "screenshot": "shadow-k1.png"}]
        # Points no light's shadow reaches, for every k.
        free = []
        for x in np.arange(-2.0, 2.01, 0.25):
            for z in np.arange(-2.0, 2.01, 0.25):
                p = np.array([x, 0.0, z])
                if np.linalg.norm(p) > 1.0 and page.visible(p, az) and all(page.ray_misses(p, page.d[i], 0.15) for i in range(data["k_max"])):
                    free.append(p)
        # Points on the sphere facing the camera, away from every light's terminator (no shadow
        # map there: the sphere is convex and the ground casts no shadow).
        cam = page.camera(az)
        normals = []
        for th in np.radians(np.arange(15, 166, 15)):
            for ph in np.radians(np.arange(0, 360, 15)):
                n = np.array([math.sin(th) * math.cos(ph), math.cos(th), math.sin(th) * math.sin(ph)])
                p = page.center + page.radius * n
                if n @ (cam - p) / np.linalg.norm(cam - p) > 0.35 and all(abs(n @ page.d[i]) > 0.2 for i in range(data["k_max"])):
                    normals.append(n)
        STATE[name + "_normals"] = normals
        sphere_points = [(page.center + page.radius * n).tolist() for n in normals]
        for k in range(1, data["k_max"] + 1):
            steps.append({"mesh": "sphere", "azimuth": az, "k": k, "points": [p.tolist() for p in free] + sphere_points, "screenshot": f"k{k}.png"})
        STATE[name] = page_check(d, {"steps": steps}, name)
        STATE[name + "_plan"] = (page, lit, dark, free)
    return f"two pages: {rooitou} (budget K = 4 in-process), {sun_page} (rule {rule.name})"


def check_data_is_the_rule():
    page, *_ = STATE["sun_plan"]
    doc = json.loads(STATE["sun_rule"].read_text())
    d, w, _ = rule_lights(STATE["sun_rule"])
    order = np.argsort(-(w @ REC709), kind="stable")
    require(np.allclose(page.d, to_tool("threejs", d[order]), atol=1e-12), "light directions (three.js frame) differ from the rule's")
    require(np.allclose(page.b, w[order], rtol=1e-12), "light weights differ from the rule's")
    sun = to_tool("threejs", STATE["sun_dir"])
    angle = math.degrees(math.acos(min(1.0, page.d[0] @ sun)))
    require(angle < 0.5, f"the heaviest light is {angle:.2f}° from the synthetic sun")
    res = doc["residual"]
    c = np.array(res["sh2"]["coefficients"])
    win = np.array(res["sh2"]["window"])
    # Rotate the rule's canonical SH to three.js's frame by re-projecting on a quadrature:
    # Σ_j c_j Y_j(M^T d') as a function of d' has coefficients ∫ (...) Y(d') dd'.
    n = 200
    u, v = np.meshgrid((np.arange(2 * n) + 0.5) / (2 * n), (np.arange(n) + 0.5) / n)
    dirs = canonical_dir(u, v).reshape(-1, 3)
    sr = (np.sin(np.pi * v) * (np.pi / n) * (2 * np.pi / (2 * n))).reshape(-1)
    f = np.array([sh_basis(x) for x in dirs]) @ (c * win[BAND][:, None])  # windowed, canonical
    y_three = np.array([sh_basis(x) for x in to_tool("threejs", dirs)])
    rotated = (y_three * sr[:, None]).T @ f
    err = np.max(np.abs(rotated - page.res)) / np.max(np.abs(page.res))
    require(err < 1e-3, f"residual SH in three.js's frame differs from the rule's rotated: {err:.1e}")
    worst = 0.0
    for name in ("rooitou", "sun"):
        pg = STATE[name + "_plan"][0]
        for step in STATE[name]["steps"]:
            k = step["k"]
            worst = max(worst, float(np.max(np.abs(np.array(step["probe_sh"]) - pg.probe(k)))))
            t = np.array(step["total_rgb"])
            require(np.allclose(t, pg.data["total_rgb"], rtol=1e-12), f"{name} k = {k}: page total {fmt(t)} vs ∫ L dω {fmt(pg.data['total_rgb'])}")
    require(worst < 1e-12, f"probe SH from the page differ from the fold formula by {worst:.1e}")
    return f"4 lights and the residual SH (re-projection error {err:.1e}) are the rule's; page probe = fold formula to {worst:.1e}; totals exact to 1e-12 for every k"


def check_shadow_opposite_sun(name):
    page, lit, dark, _ = STATE[name + "_plan"]
    require(len(lit) >= 2 and len(dark) >= 2, f"too few visible sample points: {len(lit)} lit, {len(dark)} in the shadow")
    step = STATE[name]["steps"][0]
    s = step["samples"]
    got = np.array([page.measured_irradiance(x["srgb"]) for x in s if x["srgb"] is not None])
    require(len(got) == len(s), "a sample point fell outside the canvas")
    e_lit, e_dark = got[: len(lit)], got[len(lit):]
    y_lit, y_dark = float(np.mean(e_lit @ REC709)), float(np.mean(e_dark @ REC709))
    want_lit, want_dark = page.ground_irradiance(1) @ REC709, page.ground_irradiance(1, shadowed_by=(0,)) @ REC709
    require(y_dark < 0.8 * y_lit, f"the ground away from the sun ({y_dark:.3f}) is not darker than on its side ({y_lit:.3f})")
    for what, g, w_ in (("lit", y_lit, want_lit), ("shadow", y_dark, want_dark)):
        require(abs(g / w_ - 1) < 0.06, f"{what} ground irradiance {g:.4f} vs the rule's {w_:.4f}")
    sun = page.d[0]
    return (f"sun at elevation {math.degrees(math.asin(sun[1])):.1f}°: ground E (luminance) on the sun's side {y_lit:.3f} (rule {want_lit:.3f}), "
            f"in the shadow {y_dark:.3f} (rule {want_dark:.3f}), {len(lit)} + {len(dark)} points")


def check_brightness_follows_k(name):
    page, _, _, free = STATE[name + "_plan"]
    require(len(free) >= 3, f"only {len(free)} ground points free of every shadow")
    rows, worst = [], 0.0
    for step in STATE[name]["steps"][1:]:
        k = step["k"]
        got = np.array([page.measured_irradiance(x["srgb"]) @ REC709 for x in step["samples"][: len(free)] if x["srgb"] is not None])
        g = float(np.mean(got))
        w_ = float(page.ground_irradiance(k) @ REC709)
        worst = max(worst, abs(g / w_ - 1))
        rows.append(f"k={k}: {g:.4f} (rule {w_:.4f})")
    require(worst < 0.03, f"ground irradiance vs k differs from the rule by {100 * worst:.1f}%: {'; '.join(rows)}")
    # The sphere: each point's irradiance E(n) = Σ_{i<k} B_i max(0, ω_i·n) + E_probe_k(n).
    normals = STATE[name + "_normals"]
    require(len(normals) >= 10, f"only {len(normals)} sphere points away from every terminator")
    errs, changes = [], []
    for step in STATE[name]["steps"][1:]:
        k = step["k"]
        for n, x in zip(normals, step["samples"][len(free):]):
            if x["srgb"] is None or max(x["srgb"]) > 250:  # clipped by the display
                continue
            want = page.probe_irradiance(k, n) + sum(page.b[i] * max(0.0, n @ page.d[i]) for i in range(k))
            got = page.measured_irradiance(x["srgb"])
            errs.append(abs((got @ REC709) / (want @ REC709) - 1))
    k_max = page.data["k_max"]
    for n in normals:
        e1 = page.probe_irradiance(1, n) + page.b[0] * max(0.0, n @ page.d[0])
        ek = page.probe_irradiance(k_max, n) + sum(page.b[i] * max(0.0, n @ page.d[i]) for i in range(k_max))
        changes.append(abs((ek @ REC709) / (e1 @ REC709) - 1))
    require(len(errs) >= 10, f"only {len(errs)} unclipped sphere samples")
    e = np.array(errs)
    require(np.max(e) < 0.06, f"sphere irradiance vs the rule: max {100 * np.max(e):.1f}%, mean {100 * np.mean(e):.2f}%")
    return (f"ground: {len(free)} points, within {100 * worst:.2f}%: " + "; ".join(rows) +
            f"; sphere: {len(errs)} samples over k = 1..{k_max}, within {100 * np.max(e):.1f}% (mean {100 * np.mean(e):.2f}%), "
            f"the rule's change from k = 1 to {k_max} up to {100 * max(changes):.1f}% a point")


if __name__ == "__main__":
    c = Checks("view")
    if c.run("envquad view writes the pages; headless Chromium opens them from file://", build_pages) is not None:
        for name in ("rooitou", "sun"):
            c.run(f"{name}: no console errors; first frame", open_check, name)
        c.run("the page's data and probe are the rule's, the total exact for every k", check_data_is_the_rule)
        for name in ("rooitou", "sun"):
            c.run(f"{name}: the shadow lies on the ground opposite the sun, as dark as the rule says", check_shadow_opposite_sun, name)
            c.run(f"{name}: ground brightness follows k as the rule predicts", check_brightness_follows_k, name)
    c.finish()
