"""Cross-check of `envquad bench --quality` in Mitsuba 3: the same shadowed scenes, the same
rules, rendered by a renderer users trust, against Mitsuba's own envmap Monte Carlo at equal
rays (docs/results/shadowed.md, "Mitsuba cross-check").

    target/consumers-venv/bin/python scripts/quality_mitsuba.py [--maps A.hdr B.hdr] [--out DIR]

(the consumer tier's venv: `bash .ci/consumers test_mitsuba` installs it; mitsuba 3.9.1,
scalar_rgb). For every map, one scene (the mesh on a ground plane, written as an envquad
scene file and built the same way in Mitsuba) is rendered

- in Mitsuba: the converged reference (the map's `envmap` emitter, `direct` integrator,
  `--reference-samples` emitter samples per eye ray); Mitsuba's envmap Monte Carlo with K
  emitter samples per eye ray; and every rule of K lights, each light its own `directional`
  emitter rendered alone and the images summed, so every eye ray sees every light exactly
  (Mitsuba's `direct` integrator would otherwise pick K lights at random);
- in envquad (`envquad render --scene`): the same rules (`quad`), rqmc with environment
  importance sampling at K rays, against envquad's own reference.

Both renderers use the same eye rays within each of their renders' pixels as far as they can:
envquad shares eye rays between renders by construction; Mitsuba's `stratified` sampler
nearly does (the camera's samples come first, and its per-dimension permutations do not
depend on how many emitter samples follow), but not exactly: a directional light rendered
with 1 emitter sample and with 4 (÷ 4) differs by 1.6 % relative RMSE, where `independent`
differs by 35 % and `ldsampler`, identical there, correlates the Monte Carlo with its
reference. What this leaves in Mitsuba's errors, the "floor", is measured per map: the sun
cell's light rendered with 1 emitter sample against the same light rendered with the
reference's sample count (÷ that count), relative to that image's mean. Errors near the
floor do not rank the methods. Each light is rendered with `emitter_samples = 1`: Mitsuba
3.9.1's `direct` integrator gives a delta emitter's sample MIS weight 1 without dividing by
the sample count, so with `emitter_samples = 4` a directional light comes out 4× too bright
(measured: mean 0.518 against 0.1295; docs/EXPORTS.md, "Mitsuba 3"). The map goes to Mitsuba as envquad's decoded pixels (`envquad convert` to float
EXR) repeated 4×4 (nearest): Mitsuba's envmap interpolates bilinearly with pixel i at
u = i/W, which on the repeated map differs from the piecewise-constant pixels the rules
integrate only within an eighth of an original pixel of its edges. The mesh is shaded flat
(`face_normals` in Mitsuba, `smooth = false` in envquad) so both shade the same normals.

Relative RMSE = RMSE / mean of the reference over all pixels and channels (background
pixels, black in both, included: the same normalization as bench --quality's). The
reference's own RMSE is estimated from the K-sample Monte Carlo's, scaled by √(K / S_ref).
The script prints a table and writes `mitsuba_quality.csv` to --out.
"""

import argparse
import csv
import json
import os
import pathlib
import subprocess
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "consumers"))
from _common import ENVQUAD, read_exr_rgb  # noqa: E402

import mitsuba as mi  # noqa: E402

mi.set_variant("scalar_rgb")
from mitsuba import ScalarTransform4f as T  # noqa: E402

SHARED = pathlib.Path(os.environ.get("ENVQUAD_SHARED_DATA", ROOT.parent / "shared" / "data"))
METHODS = ["balanced", "incremental", "median-cut", "variance-min"]
UPSAMPLE = 4


def run(*args):
    p = subprocess.run([ENVQUAD, *map(str, args)], capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"quality_mitsuba: envquad {' '.join(map(str, args))}: {p.stderr.strip()}")
    return p.stdout


def mesh_bounds(path):
    """Bounds of an OBJ's vertices (the scene is placed from them, as `render --mesh` frames)."""
    v = np.array([[float(t) for t in line.split()[1:4]] for line in open(path) if line.startswith("v ")])
    return v.min(axis=0), v.max(axis=0)


def scene_geometry(mesh, width, height):
    """Camera and ground for the mesh: the 3/4 view of `envquad render --mesh`
    (scene/framing.rs's defaults: azimuth 35°, elevation 18°, vertical fov 35°, 1.08× the
    bounding sphere), written out explicitly so both renderers read the same numbers."""
    lo, hi = mesh_bounds(mesh)
    centre, radius = (lo + hi) / 2, np.linalg.norm(hi - lo) / 2
    vfov = np.radians(35.0)
    hfov = 2 * np.arctan(np.tan(vfov / 2) * width / height)
    distance = 1.08 * radius / np.sin(min(vfov, hfov) / 2)
    az, el = np.radians(35.0), np.radians(18.0)
    d = np.array([np.sin(az) * np.cos(el), np.sin(el), np.cos(az) * np.cos(el)])
    return {"position": centre + d * distance, "look_at": centre, "fov_deg": 35.0, "ground": lo[1], "ground_size": 200 * radius}


def write_scene_toml(path, mesh, geo, width, height):
    f = lambda v: "[" + ", ".join(repr(float(x)) for x in v) + "]"  # noqa: E731
    path.write_text(
        f"resolution = [{width}, {height}]\n"
        f"[camera]\nposition = {f(geo['position'])}\nlook_at = {f(geo['look_at'])}\nfov_deg = {geo['fov_deg']}\n"
        f"[ground]\nheight = {float(geo['ground'])!r}\nalbedo = 0.5\nsize = {float(geo['ground_size'])!r}\n"
        f"[[mesh]]\npath = \"{mesh}\"\nalbedo = 0.8\nsmooth = false\n"
    )


def mitsuba_scene(mesh, geo, width, height, spp, emitter, emitter_samples):
    g = geo["ground"]
    return mi.load_dict({
        "type": "scene",
        "integrator": {"type": "direct", "emitter_samples": emitter_samples, "bsdf_samples": 0, "hide_emitters": True},
        "sensor": {
            "type": "perspective", "fov": geo["fov_deg"], "fov_axis": "y",
            "to_world": T().look_at(origin=geo["position"].tolist(), target=geo["look_at"].tolist(), up=[0, 1, 0]),
            "film": {"type": "hdrfilm", "width": width, "height": height, "rfilter": {"type": "box"}, "pixel_format": "rgb"},
            "sampler": {"type": "stratified", "sample_count": spp, "seed": 0},
        },
        "mesh": {"type": "obj", "filename": str(mesh), "face_normals": True,
                 "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.8, 0.8, 0.8]}}},
        "ground": {"type": "rectangle", "to_world": T().translate([0, float(g), 0]) @ T().rotate([1, 0, 0], -90) @ T().scale([float(geo["ground_size"]) / 2] * 3),
                   "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.5, 0.5, 0.5]}}},
        "light": emitter,
    })


def render(scene):
    return np.array(mi.render(scene), dtype=np.float64)[..., :3]


def rule_render(mesh, geo, width, height, spp, rule_path):
    """Σ over the rule's lights of a render lit by that light alone (exact per eye ray)."""
    rule = json.load(open(rule_path))["rules"][0]["lights"]
    lights = [(np.array(l["direction"], float), np.array(l["weight"], float)) for l in rule if max(l["weight"]) > 0]
    scene = mitsuba_scene(mesh, geo, width, height, spp, {"type": "directional", "direction": [0, -1, 0], "irradiance": {"type": "rgb", "value": [1.0, 1.0, 1.0]}}, 1)
    params = mi.traverse(scene)
    total = np.zeros((height, width, 3))
    for omega, b in lights:
        up = [1, 0, 0] if abs(omega[1]) > 0.9 else [0, 1, 0]
        # A directional emitter radiates along its local +Z: toward the scene, −ω.
        params["light.to_world"] = T().look_at(origin=[0, 0, 0], target=(-omega).tolist(), up=up)
        params["light.irradiance.value"] = mi.Color3f(*b)
        params.update()
        total += render(scene)
    return total


def eye_ray_floor(mesh, geo, width, height, spp, map_path, out, samples):
    """Relative RMSE between the map's heaviest balanced light above the horizon (N = 8: a sun
    cell on a sun map)
    rendered with 1 emitter sample and with `samples` (÷ `samples`, see the module docs): what
    Mitsuba's sampler leaves of anti-aliasing noise between renders of different sample counts."""
    rule = out / (pathlib.Path(map_path).stem + "-floor.json")
    run("build", map_path, "-n", 8, "--method", "balanced", "-o", rule, "-q")
    # The heaviest light that lights the ground (above its horizon): one below it leaves a
    # black image, whose relative RMSE is 0/0.
    lit = [l for l in json.load(open(rule))["rules"][0]["lights"] if l["direction"][1] > 0.05]
    light = max(lit, key=lambda l: sum(l["weight"]))
    omega = np.array(light["direction"], float)
    up = [1, 0, 0] if abs(omega[1]) > 0.9 else [0, 1, 0]
    em = {"type": "directional", "to_world": T().look_at(origin=[0, 0, 0], target=(-omega).tolist(), up=up), "irradiance": {"type": "rgb", "value": [float(w) for w in light["weight"]]}}
    one = render(mitsuba_scene(mesh, geo, width, height, spp, em, 1))
    many = render(mitsuba_scene(mesh, geo, width, height, spp, em, samples)) / samples
    return rel_rmse(one, many)


def rel_rmse(img, ref):
    return float(np.sqrt(np.mean((img - ref) ** 2)) / np.mean(ref))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--maps", nargs="+", default=[str(SHARED / "hdri" / m) for m in ("rooitou_park_1k.hdr", "st_fagans_interior_1k.hdr")])
    ap.add_argument("--mesh", default=str(SHARED / "meshes" / "spot.obj"))
    ap.add_argument("--lights", nargs="+", type=int, default=[4, 16, 64])
    ap.add_argument("--methods", nargs="+", default=METHODS)
    ap.add_argument("--size", default="96x72")
    ap.add_argument("--spp", type=int, default=16)
    ap.add_argument("--reference-samples", type=int, default=1024)
    ap.add_argument("--out", default=str(ROOT / "target" / "quality-mitsuba"))
    a = ap.parse_args()
    width, height = map(int, a.size.split("x"))
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    for p in [a.mesh, *a.maps]:
        if not pathlib.Path(p).is_file():
            sys.exit(f"quality_mitsuba: {p}: no such file (set ENVQUAD_SHARED_DATA)")
    mesh = pathlib.Path(a.mesh).resolve()
    geo = scene_geometry(mesh, width, height)
    scene_toml = out / "scene.toml"
    write_scene_toml(scene_toml, mesh, geo, width, height)
    rows = []
    t0 = time.time()
    for map_path in a.maps:
        name = pathlib.Path(map_path).stem
        exr = out / f"{name}.exr"
        run("convert", map_path, exr, "-q")
        px = read_exr_rgb(exr).astype(np.float32)
        big = np.repeat(np.repeat(px, UPSAMPLE, axis=0), UPSAMPLE, axis=1)
        envmap = {"type": "envmap", "bitmap": mi.Bitmap(big)}
        ref_m = render(mitsuba_scene(mesh, geo, width, height, a.spp, envmap, a.reference_samples))
        common = ["--scene", scene_toml, "--env", map_path, "--spp", a.spp, "--resolution", a.size, "--background", "none", "-q"]
        ref_e_path = out / f"{name}-reference.exr"
        run("render", *common, "--method", "reference", "--shadow-rays", 2048, "-o", ref_e_path)
        ref_e = read_exr_rgb(ref_e_path)
        agree = rel_rmse(ref_e, ref_m)
        flip = rel_rmse(ref_e[:, ::-1], ref_m)
        print(f"{name}: envquad's reference against Mitsuba's: relative RMSE {agree:.4f} (mirrored: {flip:.4f}); mean ratio {ref_e.mean() / ref_m.mean():.4f}")
        floor = eye_ray_floor(mesh, geo, width, height, a.spp, map_path, out, a.reference_samples)
        print(f"{name}: Mitsuba's eye-ray floor (the heaviest light at 1 against {a.reference_samples} emitter samples): {floor:.4f}")
        for k in a.lights:
            mc = render(mitsuba_scene(mesh, geo, width, height, a.spp, envmap, k))
            mc_err = rel_rmse(mc, ref_m)
            ref_noise = mc_err * np.sqrt(k / a.reference_samples)
            rq_path = out / f"{name}-rqmc-{k}.exr"
            run("render", *common, "--method", "rqmc", "--shadow-rays", k, "-o", rq_path)
            rq_err = rel_rmse(read_exr_rgb(rq_path), ref_e)
            rows.append({"map": name, "k": k, "method": "envmap MC / rqmc", "mitsuba": mc_err, "envquad": rq_err, "mitsuba_vs_mc": 1.0, "envquad_vs_rqmc": 1.0, "mitsuba_bias": float(mc.mean() / ref_m.mean() - 1), "reference_noise": ref_noise, "floor": floor})
            for method in a.methods:
                rule = out / f"{name}-{method}-{k}.json"
                run("build", map_path, "-n", k, "--method", method, "-o", rule, "-q")
                img_m = rule_render(mesh, geo, width, height, a.spp, rule)
                q_path = out / f"{name}-{method}-{k}-quad.exr"
                run("render", *common, "--method", "quad", "--rule", rule, "-o", q_path)
                e_m, e_e = rel_rmse(img_m, ref_m), rel_rmse(read_exr_rgb(q_path), ref_e)
                rows.append({"map": name, "k": k, "method": method, "mitsuba": e_m, "envquad": e_e, "mitsuba_vs_mc": e_m / mc_err, "envquad_vs_rqmc": e_e / rq_err, "mitsuba_bias": float(img_m.mean() / ref_m.mean() - 1), "reference_noise": ref_noise, "floor": floor})
            print(f"  K = {k} done ({time.time() - t0:.0f} s)", flush=True)
    with open(out / "mitsuba_quality.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"\n| map | K | method | Mitsuba rel. RMSE | × Mitsuba MC | envquad rel. RMSE | × envquad rqmc | mean bias (Mitsuba) |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['map']} | {r['k']} | {r['method']} | {r['mitsuba']:.4f} | {r['mitsuba_vs_mc']:.2f} | {r['envquad']:.4f} | {r['envquad_vs_rqmc']:.2f} | {100 * r['mitsuba_bias']:+.2f}% |")
    print("\nfloor (Mitsuba's eye-ray mismatch, relative RMSE): " + ", ".join(f"{m}: {f:.4f}" for m, f in sorted({(r["map"], r["floor"]) for r in rows})))
    print(f"reference noise (estimated, relative RMSE): " + ", ".join(f"{r['map']} K={r['k']}: {r['reference_noise']:.4f}" for r in rows if r["method"].startswith("envmap")))
    print(f"quality_mitsuba: {len(rows)} rows in {time.time() - t0:.0f} s → {out / 'mitsuba_quality.csv'}")


if __name__ == "__main__":
    main()
