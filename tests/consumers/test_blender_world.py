"""Blender: a budgeted rule's Suns plus its residual map as the World (`envquad export
RULE --to blender` of `envquad build --lights 4 --residual map`), rendered by Cycles and by
EEVEE against the full map as the World.

Checks:
1. The script names its residual map (RESIDUAL_MAP, beside it) and use_residual_as_world()
   puts it on the World; create() makes the 4 Suns.
2. Cycles, diffuse planes facing 4 normals (exact Suns, --sun-angle 0; "Closest" maps): the
   full map renders to ∫ L max(0, n·ω) of its pixels, the Suns + residual World to
   Σ B max(0, n·ω) + ∫ L_residual max(0, n·ω), each within 6 pixel-σ + 2e-4 (test_blender.py's
   tolerance); and (Suns + residual) − full equals the rule's own quadrature error (the Suns
   standing in for their emitters' pixels) within the two renders' noise. Counting the
   emitters twice — the Suns with the full map — would be off by the Suns' 80 % share.
3. Cycles, a 2 × 2 ground with a white sphere above it, seen from above: Suns + residual
   against the full map, image mean and the sunward ground (away from the shadow), each equal
   to the rule's quadrature error facing up within 6σ of the per-pixel differences + 0.2 %
   (measured image −0.64 %, sunward −1.10 %, quadrature −0.93 %).
4. EEVEE (headless bpy 5.0.1 renders it through EGL here, logging EGL_BAD_MATCH; ~40 s a
   render): planes facing up and sideways. The Suns alone are exact (measured −0.04 %,
   +0.04 %; tolerance 0.5 %). EEVEE's World light is a probe, not an integral: the full map as
   World renders +9.96 % / −8.73 % off the map's exact irradiance, Suns + residual +1.61 % /
   −8.06 %; the check asks the budget to be no further off than EEVEE's own full-map World
   + 2 %.
"""

import math

import numpy as np

from _common import (REC709, Checks, analytic_irradiance, envquad, export, fixture_embedded_map, fmt,
                     irradiance_piecewise_constant, read_exr_rgb, require, rule_lights, to_tool, unit, work_dir)

import bpy
from mathutils import Vector

import _blender

W = work_dir("blender_world")
NORMALS = [(0, 1, 0), (1, 0, 0), (0, 0, -1), (-0.58, 0.5, 0.8)]
RES, SPP, SIGMAS = 16, 64, 6
# EEVEE is deterministic; its World light is a probe (spherical harmonics of the World plus
# an extracted sun above its sun threshold), not an integral: measured +10 % on the full map
# as World for a plane facing up, +9.5 % on the residual alone, its Suns exact to 0.05 %.
STATE = {}


def fixtures():
    if not STATE:
        rule = work_dir("fixtures") / "budget-k4-map.json"
        if not rule.exists() or not rule.with_name(rule.stem + ".residual.exr").exists():
            envquad("build", "--lights", 4, "--residual", "map", "-o", rule, "-q")
        STATE.update(rule=rule, full=fixture_embedded_map(rule), residual=rule.with_name(rule.stem + ".residual.exr"),
                     sharp=_blender.load_script(export(rule, "blender", W / "budget_sharp.py", "--sun-angle", "0")),
                     soft=_blender.load_script(export(rule, "blender", W / "budget_soft.py")))
    return STATE


def camera(sc, at, scale):
    cam_data = bpy.data.cameras.new("cam")
    cam_data.type = "ORTHO"
    cam_data.ortho_scale = scale
    cam = bpy.data.objects.new("cam", cam_data)
    sc.collection.objects.link(cam)
    cam.location = at * 5
    cam.rotation_mode = "QUATERNION"
    cam.rotation_quaternion = at.to_track_quat("Z", "Y")
    sc.camera = cam
    return cam


def render(sc, tag):
    out = W / f"render_{tag}.exr"
    sc.render.filepath = str(out)
    bpy.ops.render.render(write_still=True)
    return read_exr_rgb(out)


def render_plane(sc, normal_canonical, tag):
    nb = Vector(to_tool("blender", unit(normal_canonical)).tolist()).normalized()
    bpy.ops.mesh.primitive_plane_add(size=1)
    plane = bpy.context.active_object
    plane.rotation_mode = "QUATERNION"
    plane.rotation_quaternion = Vector((0, 0, 1)).rotation_difference(nb)
    plane.data.materials.append(_blender.white_diffuse())
    cam = camera(sc, nb, 0.5)
    px = render(sc, tag).reshape(-1, 3)
    bpy.data.objects.remove(plane)
    bpy.data.objects.remove(cam)
    return px.mean(0) * math.pi, px.std(0) * math.pi / math.sqrt(len(px))


def check_script_names_the_residual():
    f = fixtures()
    mod = f["sharp"]
    # The script lies in another folder than the rule: it names the map by its absolute path.
    require(mod.RESIDUAL_MAP == str(f["residual"].resolve()), f"RESIDUAL_MAP {mod.RESIDUAL_MAP!r}, the map is {f['residual']}")
    sc = _blender.fresh_scene(bpy.ops.wm.read_factory_settings, SPP, RES)
    world = mod.use_residual_as_world(str(f["residual"]))
    tex = [n for n in world.node_tree.nodes if n.bl_idname == "ShaderNodeTexEnvironment"][0]
    require(bpy.path.abspath(tex.image.filepath) == str(f["residual"]), f"World image {tex.image.filepath}")
    objs = mod.create()
    require(len(objs) == 4 and all(o.data.type == "SUN" for o in objs), f"{len(objs)} objects")
    require(sc.world == world, "the World is not the scene's")
    return f"RESIDUAL_MAP = {mod.RESIDUAL_MAP!r}; 4 Suns; World = the residual map"


def check_cycles_planes():
    f = fixtures()
    d, w, _ = rule_lights(f["rule"])
    pc_full = irradiance_piecewise_constant(read_exr_rgb(f["full"]), NORMALS)
    pc_res = irradiance_piecewise_constant(read_exr_rgb(f["residual"]), NORMALS)
    sc = _blender.fresh_scene(bpy.ops.wm.read_factory_settings, SPP, RES)
    f["sharp"].use_map_as_world(str(f["full"]), interpolation="Closest")
    full = [render_plane(sc, n, f"full{k}") for k, n in enumerate(NORMALS)]
    sc = _blender.fresh_scene(bpy.ops.wm.read_factory_settings, SPP, RES)
    f["sharp"].use_residual_as_world(str(f["residual"]), interpolation="Closest")
    f["sharp"].create()
    budget = [render_plane(sc, n, f"budget{k}") for k, n in enumerate(NORMALS)]
    diffs = []
    for k, n in enumerate(NORMALS):
        (ea, sa), (eb, sb) = full[k], budget[k]
        require(np.all(np.abs(ea - pc_full[k]) <= SIGMAS * sa + 2e-4 * pc_full[k]), f"normal {n}: full map {fmt(ea)} ± {fmt(sa)} vs pixels {fmt(pc_full[k])}")
        want_b = analytic_irradiance(d, w, n) + pc_res[k]
        require(np.all(np.abs(eb - want_b) <= SIGMAS * sb + 2e-4 * want_b), f"normal {n}: Suns + residual {fmt(eb)} ± {fmt(sb)} vs {fmt(want_b)}")
        err = float((eb - ea) @ REC709 / (ea @ REC709))
        quad = float((want_b - pc_full[k]) @ REC709 / (pc_full[k] @ REC709))
        noise = SIGMAS * float(np.hypot(sa @ REC709, sb @ REC709) / (ea @ REC709)) + 4e-4
        require(abs(err - quad) <= noise, f"normal {n}: (Suns + residual)/full − 1 = {err:.3%}, quadrature {quad:.3%}, noise {noise:.3%}")
        diffs.append(err)
    return "(Suns + residual)/full − 1 per plane " + fmt(np.array(diffs) * 100) + " %"


def shadow_scene(world, tag):
    """A 2 × 2 ground, a white sphere of radius 0.25 at height 0.4, seen from above (Cycles,
    exact Suns, "Closest" maps)."""
    mod = STATE["sharp"]
    sc = _blender.fresh_scene(bpy.ops.wm.read_factory_settings, SPP, 32)
    if world == "full":
        mod.use_map_as_world(str(STATE["full"]), interpolation="Closest")
    else:
        mod.use_residual_as_world(str(STATE["residual"]), interpolation="Closest")
        mod.create()
    bpy.ops.mesh.primitive_plane_add(size=2)
    bpy.context.active_object.data.materials.append(_blender.white_diffuse())
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.25, location=(0, 0, 0.4))
    bpy.context.active_object.data.materials.append(_blender.white_diffuse())
    camera(sc, Vector((0, 0, 1)), 2.0)
    return render(sc, f"shadow_{world}_{tag}")


def check_cycles_shadow_scene():
    f = fixtures()
    a, b = shadow_scene("full", "a"), shadow_scene("budget", "b")
    d, w, _ = rule_lights(f["rule"])
    sun = to_tool("blender", d[int(np.argmax(np.array(w) @ REC709))])
    h, wd = a.shape[:2]
    ys, xs = np.mgrid[0:h, 0:wd]
    # Image x → Blender +X, row 0 → +Y (the camera looks down −Z with +Y up). The sunward
    # ground: toward the sun's azimuth and outside the sphere's disc; the shadow lies opposite.
    px, py = (xs + 0.5) / wd * 2 - 1, 1 - (ys + 0.5) / h * 2
    sunward = ((px * sun[0] + py * sun[1]) > 0.3) & (px * px + py * py > 0.3)
    up = irradiance_piecewise_constant(read_exr_rgb(f["residual"]), [(0, 1, 0)])[0] + analytic_irradiance(d, w, (0, 1, 0))
    quad = float(up @ REC709 / (irradiance_piecewise_constant(read_exr_rgb(f["full"]), [(0, 1, 0)])[0] @ REC709) - 1)
    out = {}
    for name, mask in (("image", np.ones_like(sunward)), ("sunward ground", sunward)):
        la, lb = a[mask] @ REC709, b[mask] @ REC709
        rel = lb.mean() / la.mean() - 1
        # σ of the mean difference from the per-pixel differences (noise of both renders and
        # where the two shadows differ), in 6σ; plus the rule's own quadrature error for a
        # ground facing up, which the sunward ground sees as it is.
        noise = SIGMAS * (lb - la).std() / math.sqrt(mask.sum()) / la.mean()
        require(abs(rel - quad) <= noise + 2e-3, f"{name}: (Suns + residual)/full − 1 = {rel:.2%}, quadrature {quad:.2%}, noise {noise:.2%}")
        out[name] = (rel, noise)
    return (f"image {out['image'][0]:+.2%} (6σ {out['image'][1]:.2%}), sunward ground {out['sunward ground'][0]:+.2%} "
            f"(6σ {out['sunward ground'][1]:.2%}); the rule's quadrature error facing up {quad:+.2%}")


def check_eevee_planes():
    """EEVEE (deterministic): planes facing up and sideways under the Suns alone (black World),
    the Suns + residual World, and the full map as World, against the exact irradiance (the
    analytic Σ B max(0, n·ω), the map's pixels). The Suns must be exact; EEVEE's World light
    is its own approximation (module doc), so the budget must be no further from the map's
    exact irradiance than EEVEE's rendering of the full map as World, plus 2 %."""
    f = fixtures()
    d, w, _ = rule_lights(f["rule"])
    normals = [(0, 1, 0), (1, 0, 0)]
    exact = irradiance_piecewise_constant(read_exr_rgb(f["full"]), normals)
    rel = {}
    for world in ("suns", "budget", "full"):
        sc = _blender.fresh_scene(bpy.ops.wm.read_factory_settings, SPP, 8)
        sc.render.engine = "BLENDER_EEVEE"
        sc.eevee.taa_render_samples = 16
        if world == "full":
            f["sharp"].use_map_as_world(str(f["full"]))
        elif world == "budget":
            f["sharp"].use_residual_as_world(str(f["residual"]))
        else:
            black = bpy.data.worlds.new("black")
            black.use_nodes = True
            black.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
            sc.world = black
        if world != "full":
            f["sharp"].create()
        for k, n in enumerate(normals):
            e, _ = render_plane(sc, n, f"eevee_{world}{k}")
            want = analytic_irradiance(d, w, n) if world == "suns" else exact[k]
            rel[world, k] = float(e @ REC709 / (want @ REC709) - 1)
    text = "EEVEE / exact − 1 (up, sideways): " + "; ".join(f"{wd} {rel[wd, 0]:+.2%}, {rel[wd, 1]:+.2%}" for wd in ("suns", "budget", "full"))
    print(text, flush=True)
    for k, n in enumerate(normals):
        require(abs(rel["suns", k]) <= 5e-3, f"EEVEE Suns, normal {n}: {rel['suns', k]:+.2%} off Σ B max(0, n·ω)")
        require(abs(rel["budget", k]) <= abs(rel["full", k]) + 0.02, f"EEVEE, normal {n}: Suns + residual {rel['budget', k]:+.2%}, the full map as World {rel['full', k]:+.2%}")
    return text


if __name__ == "__main__":
    c = Checks("Blender World from a budgeted rule's residual map")
    c.run("the script names the residual map and puts it on the World", check_script_names_the_residual)
    c.run("Cycles planes: full map vs Suns + residual World, the rule's quadrature error", check_cycles_planes)
    c.run("Cycles ground + sphere: Suns + residual World vs full map", check_cycles_shadow_scene)
    c.run("EEVEE planes: Suns + residual World vs the map's exact irradiance", check_eevee_planes)
    c.finish()
