"""The "Lights from HDRI" Blender extension (crates/envquad-py/blender), installed into PyPI `bpy`.

Checks:
1. The extension zip (build_extension.py: manifest + add-on + the envquad wheel under
   wheels/) installs headless with `bpy.ops.extensions.package_install_files` into a
   throw-away user extension repository (BLENDER_USER_EXTENSIONS under the work folder):
   Blender installs the bundled wheel, the add-on registers, and `import envquad` inside
   Blender resolves to that bundled wheel (nothing else on the path has envquad).
2. The operator on a World with the map as its Environment Texture (no Mapping, strength 1)
   makes one Sun per light of `envquad.build(load_map(map), n=64)` (the same call the add-on
   makes, so the same rule): each Sun's direction (world matrix on −Z, back in envquad's
   frame, as test_blender.py undoes the export) is minus the rule direction,
   energy × color = B, angle = 2 × cone angle; a second run replaces the lights.
3. Orientation and strength: a Mapping node (Point, rotation (20°, −10°, 70°)) and a
   Background strength of 0.5; the operator with N = 256, exact suns (angle 0) and "Replace"
   world. Cycles renders a diffuse ground plane with a sphere on it (shadows), seen from
   above, once lit by the World (the map, Closest interpolation) and once by the lights
   under the camera-only copy of the World. The mean luminance over the image and over each
   quarter agree within 6σ of the pixel-wise difference plus 2 % (room for the N = 256
   rule's quadrature error on shadowed ground; the measured gap is in the check's output).
   The same lights turned back as if there were no Mapping node fail that criterion (the
   check asserts it), so it does see the orientation.
4. Worlds the add-on cannot follow (no Environment Texture, a non-uniform Mapping scale, a
   mirror-ball projection) are refused with a one-line error and leave the lights alone.
"""

import math
import os
import pathlib
import subprocess
import sys

import numpy as np

from _common import REC709, ROOT, Checks, envquad_wheel, fmt, read_exr_rgb, require, to_canonical, work_dir

W = work_dir("blender_extension")
# Blender's user folders for this run only (read when bpy is imported): the extension
# repository the zip is installed into, and preferences that are not the user's.
os.environ["BLENDER_USER_EXTENSIONS"] = str(W / "extensions")
os.environ["BLENDER_USER_CONFIG"] = str(W / "config")
os.environ["BLENDER_USER_SCRIPTS"] = str(W / "scripts")

import bpy  # noqa: E402
from mathutils import Vector  # noqa: E402

import _blender  # noqa: E402

RES, SPP, SIGMAS = 32, 64, 6
EXTENSION_SRC = ROOT / "crates" / "envquad-py" / "blender"


def shared_map(name):
    """A shared map (ENVQUAD_SHARED_DATA, else ../shared/data), else the repository's asset."""
    for base in (os.environ.get("ENVQUAD_SHARED_DATA"), ROOT.parent / "shared" / "data"):
        if base and (pathlib.Path(base) / "hdri" / name).is_file():
            return pathlib.Path(base) / "hdri" / name
    return ROOT / "assets" / "rooitou_park_1k.hdr"


MAP = shared_map("kiara_1_dawn_1k.hdr")


def extension_zip():
    """ENVQUAD_BLENDER_EXTENSION (.ci/consumers builds it), else one built here from
    ENVQUAD_WHEEL or the newest target/wheels/envquad-*.whl."""
    given = os.environ.get("ENVQUAD_BLENDER_EXTENSION")
    if given:
        return pathlib.Path(given)
    wheel = envquad_wheel()
    out = subprocess.run([sys.executable, str(EXTENSION_SRC / "build_extension.py"), str(wheel), "-o", str(W / "envquad_lights.zip")], capture_output=True, text=True)
    require(out.returncode == 0, f"build_extension.py: {out.stderr.strip()}")
    return pathlib.Path(out.stdout.strip())


STATE = {}


def check_install():
    require("envquad" not in sys.modules, "envquad imported before the extension was installed")
    zip_path = extension_zip()
    result = bpy.ops.extensions.package_install_files(filepath=str(zip_path), repo="user_default", enable_on_install=True)
    require(result == {"FINISHED"}, f"package_install_files returned {result}")
    require(hasattr(bpy.ops.world, "envquad_lights_from_hdri") and hasattr(bpy.types.World, "envquad_lights"), "the add-on did not register its operator and settings")
    import envquad

    ext_root = pathlib.Path(os.environ["BLENDER_USER_EXTENSIONS"]).resolve()
    where = pathlib.Path(envquad.__file__).resolve()
    require(ext_root in where.parents, f"envquad imported from {where}, not from the extension's bundled wheel under {ext_root}")
    mod = [m for m in sys.modules if m.endswith(".envquad_lights")]
    require(mod, "no bl_ext.*.envquad_lights module")
    STATE["envquad"] = envquad
    return f"{zip_path.name} ({zip_path.stat().st_size / 1e6:.1f} MB) → {mod[0]}; envquad {envquad.__version__} from {where.parent.relative_to(ext_root)}"


def fresh_scene():
    # read_homefile, not read_factory_settings: the factory settings would also reset the
    # preferences, and with them turn the installed extension off.
    return _blender.fresh_scene(bpy.ops.wm.read_homefile, SPP, RES)


def map_world(sc, strength=1.0, rotation_deg=None, interpolation="Linear"):
    world = bpy.data.worlds.new("map")
    world.use_nodes = True
    nodes, links = world.node_tree.nodes, world.node_tree.links
    tex = nodes.new("ShaderNodeTexEnvironment")
    tex.image = bpy.data.images.load(str(MAP))
    tex.interpolation = interpolation
    background = nodes["Background"]
    background.inputs["Strength"].default_value = strength
    links.new(tex.outputs["Color"], background.inputs["Color"])
    if rotation_deg is not None:
        coords = nodes.new("ShaderNodeTexCoord")
        mapping = nodes.new("ShaderNodeMapping")
        mapping.vector_type = "POINT"
        mapping.inputs["Rotation"].default_value = [math.radians(a) for a in rotation_deg]
        links.new(coords.outputs["Generated"], mapping.inputs["Vector"])
        links.new(mapping.outputs["Vector"], tex.inputs["Vector"])
    sc.world = world
    return world


def run_operator(world, count, method="incremental", use_cell_angle=True, sun_angle=0.0, world_mode="KEEP"):
    s = world.envquad_lights
    s.count, s.method, s.use_cell_angle, s.sun_angle, s.world_mode = count, method, use_cell_angle, sun_angle, world_mode
    result = bpy.ops.world.envquad_lights_from_hdri()
    require(result == {"FINISHED"}, f"operator returned {result}")
    bpy.context.view_layer.update()
    coll = bpy.data.collections["envquad lights"]
    return sorted(coll.objects, key=lambda o: o["envquad_light"])


def check_lights_are_the_rule():
    envquad = STATE["envquad"]
    sc = fresh_scene()
    world = map_world(sc)
    run_operator(world, 64)
    objs = run_operator(world, 64)  # a second run replaces the first
    require(len(objs) == 64 and len(bpy.data.lights) == 64, f"{len(objs)} suns, {len(bpy.data.lights)} light data after two runs")
    rule = envquad.build(envquad.load_map(MAP, projection="latlong"), n=64)
    d = rule.directions / np.linalg.norm(rule.directions, axis=1, keepdims=True)
    w, cone = rule.weights, rule.cone_angles_deg
    worst = 0.0
    for i, obj in enumerate(objs):
        require(obj.type == "LIGHT" and obj.data.type == "SUN", f"{obj.name} is {obj.type}")
        travel = np.array(obj.matrix_world.to_3x3() @ Vector((0, 0, -1)))
        toward = to_canonical("blender", -travel / np.linalg.norm(travel))
        worst = max(worst, float(np.linalg.norm(toward - d[i])))
        require(np.linalg.norm(toward - d[i]) < 1e-5, f"light {i}: {fmt(toward)} vs rule {fmt(d[i])}")
        b = np.array(obj.data.color) * obj.data.energy
        require(np.all(np.abs(b - w[i]) <= 1e-5 * np.maximum(1, w[i])), f"light {i}: energy x color {fmt(b)} vs B {fmt(w[i])}")
        require(abs(obj.data.angle - math.radians(min(180, 2 * cone[i]))) < 1e-5, f"light {i}: angle {obj.data.angle} vs 2 x {cone[i]}°")
    require(sc.world == world, "'Keep' changed the scene's World")
    return f"{MAP.name}: 64 suns, max direction error {worst:.1e}"


def object_scene(sc):
    """A white diffuse ground (4 × 4, Z up) with a sphere on it, an orthographic camera above."""
    mat = _blender.white_diffuse()
    bpy.ops.mesh.primitive_plane_add(size=4)
    bpy.context.active_object.data.materials.append(mat)
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.5, location=(0.3, -0.2, 0.5), segments=48, ring_count=24)
    bpy.ops.object.shade_smooth()
    bpy.context.active_object.data.materials.append(mat)
    cam_data = bpy.data.cameras.new("cam")
    cam_data.type = "ORTHO"
    cam_data.ortho_scale = 3.0
    cam = bpy.data.objects.new("cam", cam_data)
    sc.collection.objects.link(cam)
    cam.location = (0, 0, 6)
    sc.camera = cam


def render(sc, tag):
    out = W / f"render_{tag}.exr"
    sc.render.filepath = str(out)
    bpy.ops.render.render(write_still=True)
    return read_exr_rgb(out) @ REC709


def compare(lights, world):
    """lights/world − 1 of the mean luminance over the image and over each of its quarters,
    and 6σ of it: σ from the spread of the pixel-wise difference (the scene's own structure,
    shared by both renders, cancels; Cycles' sample patterns make pixel σ optimistic by about
    1.4×, test_blender.py, hence 6σ)."""
    h, w = world.shape
    parts = [(slice(None), slice(None))] + [(slice(y, y + h // 2), slice(x, x + w // 2)) for y in (0, h // 2) for x in (0, w // 2)]
    rel, noise = [], []
    for p in parts:
        diff, base = (lights - world)[p], world[p].mean()
        rel.append(diff.mean() / base)
        noise.append(SIGMAS * diff.std() / math.sqrt(diff.size) / base)
    return np.array(rel), np.array(noise)


def check_render_matches_world():
    sc = fresh_scene()
    world = map_world(sc, strength=0.5, rotation_deg=(20, -10, 70), interpolation="Closest")
    object_scene(sc)
    by_world = render(sc, "world")
    objs = run_operator(world, 256, use_cell_angle=False, sun_angle=0.0, world_mode="REPLACE")
    require(sc.world != world and sc.world.get("envquad_lights_source") == world.name, f"'Replace' left World '{sc.world.name}'")
    require(bpy.data.worlds.get(world.name) is not None, "'Replace' removed the original World")
    rel, noise = compare(render(sc, "lights"), by_world)
    require(np.all(np.abs(rel) <= noise + 0.02), f"lights/world − 1 (whole, quarters) = {fmt(rel * 100)} %, noise {fmt(noise * 100)} %")
    # The same lights placed as if there were no Mapping node: the check must see it.
    turn = world_rotation(world).to_quaternion().inverted()
    for obj in objs:
        obj.rotation_quaternion = turn @ obj.rotation_quaternion
    bad, bad_noise = compare(render(sc, "unrotated"), by_world)
    require(np.any(np.abs(bad) > bad_noise + 0.02), f"lights without the Mapping's rotation also pass: {fmt(bad * 100)} %")
    return f"lights/world − 1 (whole image, quarters) = {fmt(rel * 100)} %, 6σ {fmt(noise * 100)} %; without the rotation {fmt(bad * 100)} %"


def check_refusals():
    """A World the add-on cannot follow is refused with one line and no light changes."""
    sc = fresh_scene()
    world = map_world(sc)
    before = len(run_operator(world, 8))
    cases = []
    plain = bpy.data.worlds.new("plain")
    plain.use_nodes = True
    cases.append((plain, "must come from an Environment Texture"))
    scaled = map_world(sc, rotation_deg=(0, 0, 30))
    scaled.node_tree.nodes["Mapping"].inputs["Scale"].default_value = (1, 2, 1)
    cases.append((scaled, "only a uniform positive scale"))
    ball = map_world(sc)
    ball.node_tree.nodes["Environment Texture"].projection = "MIRROR_BALL"
    cases.append((ball, "projection is MIRROR_BALL"))
    for w, want in cases:
        sc.world = w
        try:
            bpy.ops.world.envquad_lights_from_hdri()
        except RuntimeError as e:  # bpy raises an operator's ERROR report
            msg = str(e)
        else:
            raise AssertionError(f"World '{w.name}' was accepted")
        require(want in msg and "\n" not in msg.strip(), f"World '{w.name}': {msg!r}")
        require(len(bpy.data.collections["envquad lights"].objects) == before, "a refused run changed the lights")
    return f"{len(cases)} Worlds refused, e.g. {msg.strip()!r}"


def world_rotation(world):
    """The Mapping node's world-from-map rotation, as the add-on reads it (Point: Rᵀ)."""
    from mathutils import Euler

    return Euler(tuple(world.node_tree.nodes["Mapping"].inputs["Rotation"].default_value), "XYZ").to_matrix().transposed()


if __name__ == "__main__":
    c = Checks(f"bpy {bpy.app.version_string} extension")
    if c.run("the extension zip installs headless and brings its envquad wheel", check_install) is not None:
        c.run("operator: one Sun per light of envquad.build on the World's map", check_lights_are_the_rule)
        c.run("operator under a Mapping rotation and strength 0.5, 'Replace': Cycles render = the World's", check_render_matches_world)
        c.run("a World it cannot follow is refused with one line, the lights unchanged", check_refusals)
    c.finish()
