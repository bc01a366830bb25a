"""glTF 2.0: the Khronos glTF Validator (npm `gltf-validator`) and three.js's GLTFLoader
(npm `three`) read envquad's `.gltf`.

Checks:
1. The validator reports no errors and no warnings (it knows KHR_lights_punctual, so the
   lights are validated against the extension's schema: type, color in [0, 1], intensity ≥ 0,
   one light per node, unit rotation quaternions). The same validator does report errors for
   a deliberately broken copy, so the clean report means something.
2. GLTFLoader turns every light into a THREE.DirectionalLight whose world direction of travel
   (its node's −Z, as KHR_lights_punctual defines) is, back in envquad's frame, minus the
   rule direction; color × intensity = lux_per_unit × B (checked with --lux-per-unit 683).
3. A budgeted rule (K = 4) with --residual map and with --residual sh2: the export adds an
   EXT_lights_image_based light. The validator still reports 0 errors and 0 warnings (it does
   not know the extension: one UNSUPPORTED_EXTENSION info, and the specular images, which only
   the extension references, as UNUSED_OBJECT infos). Babylon's glTF loader
   (@babylonjs/loaders, NullEngine, gltf_babylon_check.mjs) reads it: the 4 DirectionalLights
   (direction of travel = −rule direction in glTF's frame to 1e-6 — Babylon's world matrices
   are float32 — diffuse × intensity = B to 1e-9), and the environment texture: 64² with 3 mips of 6 faces (64, 32, 16),
   lodGenerationScale (3 − 1)/log2 64, the sphericalPolynomial it builds from
   irradianceCoefficients × intensity evaluated as the PBR shader does equal to the rule's
   windowed irradiance / π at 6 normals to 1e-9 (relative to the largest). The images
   themselves, decoded as RGBD: every mip's solid-angle mean is residual.total / 4π within
   0.2 % (measured 6.0e-4 map, 1.7e-4 sh2), and Babylon's own CubeMapToSphericalPolynomialTools on
   mip 0 gives — for the residual map — the rule's unwindowed SH irradiance / π within 0.3 %
   of its largest value (measured 9.8e-4: cube resampling and 8-bit RGBD), which checks the
   faces' order, orientation and frame; for sh2 (mip 0 holds E/π of the windowed SH) the
   cosine lobe applied twice, Σ Â_l² w_l c Y / π², within 0.3 % (measured 5.6e-5).
"""

import json
import os
import subprocess

import numpy as np

from _common import HERE, NODE_MODULES, Checks, envquad, export, fixture_rule, fmt, require, rule_lights, to_canonical, work_dir

W = work_dir("gltf")


def node_check(path):
    p = subprocess.run(["node", str(HERE / "gltf_check.mjs"), str(path)], capture_output=True, text=True,
                       env={**os.environ, "CONSUMERS_NODE_MODULES": NODE_MODULES}, timeout=300)
    require(p.returncode == 0, f"node gltf_check.mjs failed: {p.stderr.strip()[-2000:]}")
    return json.loads(p.stdout)


VERSIONS = {}


def check_validator_clean():
    rule = fixture_rule(64)
    out = node_check(export(rule, "gltf", W / "lights.gltf"))
    VERSIONS.update(validator=out["validator"]["version"], three=out["three"])
    issues = out["validator"]["issues"]
    codes = sorted({m["code"] for m in issues["messages"]})
    require(issues["numErrors"] == 0 and issues["numWarnings"] == 0, f"validator: {issues['numErrors']} errors, {issues['numWarnings']} warnings: {codes}")
    require("UNSUPPORTED_EXTENSION" not in codes, "the validator does not know KHR_lights_punctual")
    require(out["validator"]["extensionsUsed"] == ["KHR_lights_punctual"], f"extensionsUsed {out['validator']['extensionsUsed']}")
    return f"gltf-validator {out['validator']['version']}: 0 errors, 0 warnings, {issues['numInfos']} infos, {issues['numHints']} hints"


def check_validator_catches_a_broken_copy():
    rule = fixture_rule(16)
    doc = json.loads(export(rule, "gltf", W / "good.gltf").read_text())
    light = doc["extensions"]["KHR_lights_punctual"]["lights"][0]
    light["type"] = "directionl"
    light["intensity"] = -1.0
    doc["nodes"][1]["rotation"] = [0.0, 0.0, 0.0, 2.0]
    bad = W / "broken.gltf"
    bad.write_text(json.dumps(doc))
    issues = node_check(bad)["validator"]["issues"]
    pointers = {m["pointer"] for m in issues["messages"]}
    want = {"/extensions/KHR_lights_punctual/lights/0/type", "/extensions/KHR_lights_punctual/lights/0/intensity", "/nodes/1/rotation/3"}
    require(want <= pointers and issues["numErrors"] >= 2, f"the validator missed some of {sorted(want)}: {issues['messages']}")
    return f"{issues['numErrors']} errors, {issues['numWarnings']} warnings at " + ", ".join(sorted(want))


def check_three_reads_lights(lux_per_unit):
    rule = fixture_rule(64)
    out = node_check(export(rule, "gltf", W / f"lights_{lux_per_unit}.gltf", "--lux-per-unit", str(lux_per_unit)))
    d, w, _ = rule_lights(rule)
    require(out["threeError"] is None, f"GLTFLoader failed: {out['threeError']}")
    lights = sorted(out["lights"], key=lambda l: l["name"])
    require(len(lights) == len(d), f"GLTFLoader made {len(lights)} DirectionalLights, rule has {len(d)}")
    worst = 0.0
    for i, l in enumerate(lights):
        toward = to_canonical("gltf", -np.array(l["travel"]))
        worst = max(worst, float(np.linalg.norm(toward - d[i])))
        require(np.linalg.norm(toward - d[i]) < 1e-9, f"light {i}: {fmt(toward)} vs rule {fmt(d[i])}")
        b = np.array(l["color"]) * l["intensity"] / lux_per_unit
        require(np.allclose(b, w[i], rtol=1e-9, atol=1e-12), f"light {i}: color x intensity / {lux_per_unit} = {fmt(b)} vs B {fmt(w[i])}")
    return f"three r{out['three']}: {len(lights)} DirectionalLights, max direction error {worst:.1e}"


Y = [0.28209479177387814, 0.4886025119029199, 1.0925484305920792, 0.31539156525252005, 0.5462742152960396]
LOBE = [np.pi, 2 * np.pi / 3, np.pi / 4]
BAND = [0, 1, 1, 1, 2, 2, 2, 2, 2]


def sh_basis(d):
    x, y, z = d
    return np.array([Y[0], Y[1] * y, Y[1] * z, Y[1] * x, Y[2] * x * y, Y[2] * y * z, Y[3] * (3 * z * z - 1), Y[2] * x * z, Y[4] * (x * x - y * y)])


def budget_rule(kind):
    rule = work_dir("fixtures") / f"budget-k4-{kind}.json"
    if not rule.exists() or (kind == "map" and not rule.with_name(rule.stem + ".residual.exr").exists()):
        envquad("build", "--lights", 4, "--residual", kind, "-o", rule, "-q")
    return rule


def check_ibl_validator(kind):
    out = node_check(export(budget_rule(kind), "gltf", W / f"budget_{kind}.gltf"))
    issues = out["validator"]["issues"]
    codes = {(m["code"], m["severity"]) for m in issues["messages"]}
    require(issues["numErrors"] == 0 and issues["numWarnings"] == 0, f"validator: {issues['numErrors']} errors, {issues['numWarnings']} warnings: {sorted(codes)}")
    require(out["validator"]["extensionsUsed"] == ["EXT_lights_image_based", "KHR_lights_punctual"] or sorted(out["validator"]["extensionsUsed"]) == ["EXT_lights_image_based", "KHR_lights_punctual"],
            f"extensionsUsed {out['validator']['extensionsUsed']}")
    unsupported = [m for m in issues["messages"] if m["code"] == "UNSUPPORTED_EXTENSION"]
    require(len(unsupported) == 1 and "EXT_lights_image_based" in unsupported[0]["message"], f"unsupported: {unsupported}")
    return f"0 errors, 0 warnings; infos: {issues['numInfos']} ({', '.join(sorted({c for c, _ in codes}))})"


def babylon_check(path):
    p = subprocess.run(["node", str(HERE / "gltf_babylon_check.mjs"), str(path)], capture_output=True, text=True,
                       env={**os.environ, "CONSUMERS_NODE_MODULES": NODE_MODULES}, timeout=300)
    require(p.returncode == 0, f"node gltf_babylon_check.mjs failed: {(p.stderr + p.stdout).strip()[-2000:]}")
    return json.loads(p.stdout.strip().splitlines()[-1])


def check_babylon_reads_ibl(kind):
    rule = budget_rule(kind)
    out = babylon_check(export(rule, "gltf", W / f"budget_{kind}.gltf"))
    d, w, _ = rule_lights(rule)
    lights = sorted(out["lights"], key=lambda l: l["name"])
    require(out["rightHanded"] is True and len(lights) == len(d) == 4, f"{len(lights)} DirectionalLights, rule has {len(d)}")
    worst_dir = 0.0
    for i, l in enumerate(lights):
        toward = to_canonical("gltf", -np.array(l["travel"]))
        worst_dir = max(worst_dir, float(np.linalg.norm(toward - d[i])))
        require(np.linalg.norm(toward - d[i]) < 1e-6, f"light {i}: {fmt(toward)} vs rule {fmt(d[i])}")
        got = np.array(l["diffuse"]) * l["intensity"]
        require(np.allclose(got, w[i], rtol=1e-9, atol=0), f"light {i}: diffuse x intensity {fmt(got)} vs B {fmt(w[i])}")
    env = out["env"]
    require(env is not None and env["isCube"], "no environment cube texture")
    require(env["size"] == 64 and env["mips"] == [6, 6, 6], f"size {env['size']}, mips {env['mips']}")
    require(env["mipSizes"] == [[[s, s]] * 6 for s in (64, 32, 16)], f"mip sizes {env['mipSizes']}")
    require(abs(env["lodGenerationScale"] - 2 / 6) < 1e-15, f"lodGenerationScale {env['lodGenerationScale']}")
    res = json.loads(rule.read_text())["residual"]
    c = np.array(res["sh2"]["coefficients"])
    win = np.array(res["sh2"]["window"])
    total = np.array(res["total"])
    worst_sh = worst_faces = 0.0
    for n, got, faces in zip(env["normals"], env["irradianceOverPi"], env["mip0IrradianceOverPi"]):
        yb = sh_basis(to_canonical("gltf", np.array(n, float) / np.linalg.norm(n)))
        want = sum(LOBE[BAND[i]] * win[BAND[i]] * yb[i] * c[i] for i in range(9)) / np.pi
        err = float(np.max(np.abs(np.array(got) - want)) / np.max(want))
        worst_sh = max(worst_sh, err)
        require(err < 1e-9, f"normal {n}: Babylon's irradiance/pi {fmt(got)} vs rule {fmt(want)}")
        if kind == "map":
            image = sum(LOBE[BAND[i]] * yb[i] * c[i] for i in range(9)) / np.pi
        else:
            image = sum(LOBE[BAND[i]] ** 2 * win[BAND[i]] * yb[i] * c[i] for i in range(9)) / np.pi ** 2
        ef = float(np.max(np.abs(np.array(faces) - image)) / np.max(image))
        worst_faces = max(worst_faces, ef)
        require(ef < 3e-3, f"normal {n}: Babylon's SH of the decoded mip 0 {fmt(faces)} vs {fmt(image)} ({ef:.1e})")
    worst_mean = 0.0
    for m, mean in enumerate(env["mipMeans"]):
        e = float(np.max(np.abs(np.array(mean) / (total / (4 * np.pi)) - 1)))
        worst_mean = max(worst_mean, e)
        require(e < 2e-3, f"mip {m}: mean {fmt(mean)} vs residual.total/4pi {fmt(total / (4 * np.pi))}")
    return (f"Babylon {out['babylon']}: 4 lights (direction error {worst_dir:.1e}), cube 64² x 3 mips; SH from irradianceCoefficients within {worst_sh:.1e}; "
            f"decoded mip 0's own SH within {worst_faces:.1e}; mip means within {worst_mean:.1e}")


if __name__ == "__main__":
    c = Checks("glTF (gltf-validator + three.js GLTFLoader)")
    c.run("Khronos validator: no errors, no warnings", check_validator_clean)
    c.run("Khronos validator reports a broken copy", check_validator_catches_a_broken_copy)
    c.run("GLTFLoader: directions from node rotations (-Z), color x intensity = B", check_three_reads_lights, 1.0)
    c.run("GLTFLoader with --lux-per-unit 683", check_three_reads_lights, 683.0)
    for kind in ("map", "sh2"):
        c.run(f"budgeted rule, --residual {kind}: EXT_lights_image_based passes the validator", check_ibl_validator, kind)
        c.run(f"budgeted rule, --residual {kind}: Babylon's glTF loader reads the lights and the image-based light", check_babylon_reads_ibl, kind)
    c.finish()
