"""Blender (PyPI `bpy`, Blender as a Python module) runs envquad's script and Cycles renders it.

Checks:
1. The exported script, imported and its create() called inside bpy, makes one Sun light per
   rule light in the collection "envquad lights"; a second call replaces them. Each Sun's
   direction (its world matrix applied to −Z, the way a Sun shines) turned back into
   envquad's frame is minus the rule direction; energy × color = B; angle = 2 × cone angle.
2. Cycles, lights only (exported with --sun-angle 0: exact directional lights), world black:
   a diffuse plane facing n renders to the exact Σ B_i max(0, n·ω_i) within its noise.
3. Cycles, the map only, set up by the script's own use_map_as_world() with "Closest"
   interpolation (the map as the piecewise-constant function the rule integrates): the plane
   renders to ∫ L max(0, n·ω) dω computed from the pixels in envquad's frame. With 2 and 3
   Blender's reading of both the lights and the map is tied to the canonical frame: a
   rotated or mirrored export fails on the planes facing sideways.
4. Alignment: lights (N = 256) minus map, per plane, equals the rule's own quadrature error
   within the two renders' noise.
5. Soft suns (the default export: angle = the cell's 2 × cone angle): Blender scales a Sun of
   any angle so that a surface facing it receives `energy`; so each light gives
   B · ∫_cap max(0, n·ω) dω / ∫_cap (c·ω) dω over its disc (exactly B · n·c while the disc is
   above the plane's horizon), and the render matches that sum within noise.
"""

import math

import numpy as np

from _common import (REC709, Checks, analytic_irradiance, export, fixture_embedded_map, fixture_rule, fmt,
                     irradiance_piecewise_constant, read_exr_rgb, require, rule_lights, to_canonical, to_tool, unit,
                     work_dir)

import bpy
from mathutils import Vector

import _blender

W = work_dir("blender")
NORMALS = [(0, 1, 0), (1, 0, 0), (0, 0, -1), (-0.58, 0.5, 0.8), (0.6, -0.2, -0.8)]
RES, SPP = 16, 64
# Tolerances are in units of the render's own noise, σ = (spread of the pixels)/√pixels.
# Cycles' per-pixel sample patterns are correlated, so that σ is optimistic: the spread of
# the means of independent renders (different seeds) came out 1.4× larger (soft suns,
# 8 seeds). 6 pixel-σ is therefore about 4 true σ.
SIGMAS = 6


def fresh_scene():
    return _blender.fresh_scene(bpy.ops.wm.read_factory_settings, SPP, RES)


def black_world(sc):
    world = bpy.data.worlds.new("black")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
    sc.world = world


def render_plane(sc, normal_canonical, tag):
    """Irradiance on a white diffuse plane facing `normal_canonical`: π × mean pixel."""
    nb = Vector(to_tool("blender", unit(normal_canonical)).tolist()).normalized()
    bpy.ops.mesh.primitive_plane_add(size=1)
    plane = bpy.context.active_object
    plane.rotation_mode = "QUATERNION"
    plane.rotation_quaternion = Vector((0, 0, 1)).rotation_difference(nb)
    plane.data.materials.append(_blender.white_diffuse())
    cam_data = bpy.data.cameras.new("cam")
    cam_data.type = "ORTHO"
    cam_data.ortho_scale = 0.5
    cam = bpy.data.objects.new("cam", cam_data)
    sc.collection.objects.link(cam)
    cam.location = nb * 5
    cam.rotation_mode = "QUATERNION"
    cam.rotation_quaternion = nb.to_track_quat("Z", "Y")
    sc.camera = cam
    out = W / f"render_{tag}.exr"
    sc.render.filepath = str(out)
    bpy.ops.render.render(write_still=True)
    px = read_exr_rgb(out).reshape(-1, 3)
    bpy.data.objects.remove(plane)
    bpy.data.objects.remove(cam)
    return px.mean(0) * math.pi, px.std(0) * math.pi / math.sqrt(len(px))


def check_script_creates_suns():
    rule = fixture_rule(64)
    path = export(rule, "blender", W / "suns64.py")
    fresh_scene()
    mod = _blender.load_script(path)
    mod.create()
    objs = mod.create()  # a second run replaces the first
    bpy.context.view_layer.update()  # evaluate matrix_world from the rotations the script set
    coll = bpy.data.collections[mod.COLLECTION]
    require(len(coll.objects) == 64 and len(objs) == 64, f"{len(coll.objects)} objects in the collection after two runs")
    d, w, cone = rule_lights(rule)
    worst = 0.0
    for i, obj in enumerate(sorted(coll.objects, key=lambda o: o["envquad_light"])):
        require(obj.type == "LIGHT" and obj.data.type == "SUN", f"{obj.name} is {obj.type}/{getattr(obj.data, 'type', None)}")
        travel = np.array(obj.matrix_world.to_3x3() @ Vector((0, 0, -1)))
        toward = to_canonical("blender", -travel / np.linalg.norm(travel))
        worst = max(worst, float(np.linalg.norm(toward - d[i])))
        require(np.linalg.norm(toward - d[i]) < 1e-5, f"light {i}: {fmt(toward)} vs rule {fmt(d[i])}")
        b = np.array(obj.data.color) * obj.data.energy
        require(np.all(np.abs(b - w[i]) <= 1e-5 * np.maximum(1, w[i])), f"light {i}: energy x color {fmt(b)} vs B {fmt(w[i])}")
        require(abs(obj.data.angle - math.radians(min(180, 2 * cone[i]))) < 1e-5, f"light {i}: angle {obj.data.angle}")
    return f"64 suns, max direction error {worst:.1e} (float32 matrices)"


def check_lights_render_exact():
    rule = fixture_rule(64)
    mod = _blender.load_script(export(rule, "blender", W / "suns64_sharp.py", "--sun-angle", "0"))
    sc = fresh_scene()
    black_world(sc)
    mod.create()
    d, w, _ = rule_lights(rule)
    worst = 0.0
    for k, n in enumerate(NORMALS):
        e, se = render_plane(sc, n, f"suns{k}")
        a = analytic_irradiance(d, w, n)
        require(np.all(np.abs(e - a) <= SIGMAS * se + 1e-4 * a), f"normal {n}: Cycles {fmt(e)} ± {fmt(se)} vs exact {fmt(a)}")
        worst = max(worst, float(np.max(np.abs(e - a) / np.maximum(se, 1e-9))))
    return f"{len(NORMALS)} planes, worst {worst:.1f} pixel-σ"


STATE = {}


def check_map_render_matches_pixels():
    rule = fixture_rule(256)
    emb = fixture_embedded_map(rule)
    mod = _blender.load_script(export(rule, "blender", W / "suns256_sharp.py", "--sun-angle", "0"))
    sc = fresh_scene()
    mod.use_map_as_world(str(emb), interpolation="Closest")
    pc = irradiance_piecewise_constant(read_exr_rgb(emb), NORMALS)
    renders = []
    for k, n in enumerate(NORMALS):
        e, se = render_plane(sc, n, f"map{k}")
        require(np.all(np.abs(e - pc[k]) <= SIGMAS * se + 2e-4 * pc[k]), f"normal {n}: Cycles {fmt(e)} ± {fmt(se)} vs pixels {fmt(pc[k])}")
        renders.append((e, se))
    STATE.update(pc=pc, renders=renders, mod=mod)
    return "planes " + ", ".join(fmt(e) for e, _ in renders)


def check_lights_match_map():
    require("renders" in STATE, "needs the map renders of the previous check")
    rule = fixture_rule(256)
    d, w, _ = rule_lights(rule)
    sc = fresh_scene()
    black_world(sc)
    STATE["mod"].create()
    errs = []
    for k, n in enumerate(NORMALS):
        q, sq = render_plane(sc, n, f"suns256_{k}")
        r, sr = STATE["renders"][k]
        pc = STATE["pc"][k]
        err = float((q - r) @ REC709 / (r @ REC709))
        quad = float((analytic_irradiance(d, w, n) - pc) @ REC709 / (pc @ REC709))
        noise = SIGMAS * float(np.hypot(sq @ REC709, sr @ REC709) / (r @ REC709)) + 2e-4
        require(abs(err - quad) <= noise, f"normal {n}: suns/map − 1 = {err:.3%}, rule quadrature error {quad:.3%}, noise {noise:.3%}")
        errs.append(err)
    return "suns/map − 1 per plane " + fmt(np.array(errs) * 100) + " %"


def soft_irradiance(dirs, weights, cones_deg, normal, k=4096):
    """Σ B_i · mean over the cap of max(0, n·ω) / mean over the cap of (c_i·ω), with the cap
    sampled uniformly in solid angle (stratified in cos β and φ)."""
    n = unit(normal)
    j = (np.arange(k) + 0.5) / k
    phi = 2 * np.pi * ((np.arange(k) * 0.6180339887498949) % 1.0)
    total = np.zeros(3)
    for c, b, cone in zip(dirs, weights, cones_deg):
        a = math.radians(min(90.0, cone))  # the export's angle is 2 × cone, capped at 180°
        cb = 1 - j * (1 - math.cos(a))
        sb = np.sqrt(np.maximum(0, 1 - cb * cb))
        t = np.cross(c, [1.0, 0, 0] if abs(c[0]) < 0.9 else [0, 1.0, 0])
        t /= np.linalg.norm(t)
        u = np.cross(c, t)
        om = np.outer(cb, c) + np.outer(sb * np.cos(phi), t) + np.outer(sb * np.sin(phi), u)
        total += b * np.maximum(0, om @ n).mean() / cb.mean()
    return total


def check_soft_suns():
    rule = fixture_rule(64)
    mod = _blender.load_script(export(rule, "blender", W / "suns64_soft.py"))
    sc = fresh_scene()
    sc.cycles.samples = 4 * SPP  # soft suns are noisier than point suns
    black_world(sc)
    mod.create()
    d, w, cone = rule_lights(rule)
    worst, moved = 0.0, 0.0
    for k, n in enumerate(NORMALS):
        e, se = render_plane(sc, n, f"soft{k}")
        want = soft_irradiance(d, w, cone, n)
        require(np.all(np.abs(e - want) <= SIGMAS * se + 2e-4 * want), f"normal {n}: Cycles {fmt(e)} ± {fmt(se)} vs soft-sun sum {fmt(want)}")
        worst = max(worst, float(np.max(np.abs(e - want) / np.maximum(se, 1e-9))))
        moved = max(moved, float(abs((want - analytic_irradiance(d, w, n)) @ REC709 / (want @ REC709))))
    return f"{len(NORMALS)} planes, worst {worst:.1f} pixel-σ; soft and point suns differ by up to {moved:.2%}"


if __name__ == "__main__":
    c = Checks(f"bpy {bpy.app.version_string} Cycles")
    c.run("script creates one Sun per light (direction, energy x color, angle)", check_script_creates_suns)
    c.run("suns (--sun-angle 0) on a diffuse plane = exact Σ B max(0, n·ω)", check_lights_render_exact)
    c.run("map as World Environment Texture (Closest) = ∫ L max(0, n·ω) of the pixels", check_map_render_matches_pixels)
    c.run("alignment: suns (N = 256) − map = the rule's quadrature error", check_lights_match_map)
    c.run("soft suns (angle = 2 cone): Blender keeps energy on facing surfaces", check_soft_suns)
    c.finish()
