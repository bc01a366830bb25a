"""bpy helpers shared by the Blender checks (test_blender.py, test_blender_extension.py,
test_blender_world.py): a fresh scene set up for Cycles' deterministic, unfiltered renders,
an exported script loaded as a module, a white diffuse material."""

import importlib.util

import bpy


def load_script(path):
    """The Python file `path` (an `envquad export --to blender` script) as a module."""
    spec = importlib.util.spec_from_file_location(path.stem.replace("-", "_"), path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def white_diffuse():
    """A new material: a white Diffuse BSDF in place of the Principled one."""
    mat = bpy.data.materials.new("white")
    mat.use_nodes = True
    nodes = mat.node_tree.nodes
    nodes.remove(nodes["Principled BSDF"])
    diffuse = nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = (1, 1, 1, 1)
    mat.node_tree.links.new(diffuse.outputs["BSDF"], nodes["Material Output"].inputs["Surface"])
    return mat


def fresh_scene(reset, spp, res):
    """Empties the file with `reset` (bpy.ops.wm.read_factory_settings, or read_homefile where
    the preferences must survive: the factory settings would turn an installed extension off),
    then sets Cycles on the CPU to `spp` samples without adaptive sampling or denoising, direct
    light only (max_bounces 0), a box pixel filter, `res`² pixels, 32-bit float EXR output and
    the Standard view transform. Returns the scene."""
    reset(use_empty=True)
    sc = bpy.context.scene
    sc.render.engine = "CYCLES"
    sc.cycles.device = "CPU"
    sc.cycles.samples = spp
    sc.cycles.use_adaptive_sampling = False
    sc.cycles.use_denoising = False
    sc.cycles.max_bounces = 0
    sc.cycles.pixel_filter_type = "BOX"
    sc.render.resolution_x = sc.render.resolution_y = res
    sc.render.resolution_percentage = 100
    sc.render.image_settings.file_format = "OPEN_EXR"
    sc.render.image_settings.color_depth = "32"
    sc.view_settings.view_transform = "Standard"
    return sc
