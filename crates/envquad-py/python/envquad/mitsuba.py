"""Mitsuba 3 `directional` emitters from a rule, for `mi.load_dict`.

The mapping is that of `envquad export --to mitsuba-py` (crates/envquad/src/export/mitsuba.rs):
Mitsuba's world frame is envquad's canonical frame (+Y up; the same map as
`{'type': 'envmap'}` with the default `to_world` lines up); `direction` is the direction
light travels, minus the rule's scene-to-light direction; `irradiance` is the weight B_i as
RGB (map units x sr, no colour split); `sampling_weight` is B_i's Rec. 709 luminance
(at least 1e-12), so that Mitsuba picks the lights in proportion to their strength. Lights
of zero weight are left out, as the export leaves them out.

Recipe (docs/PYTHON.md):

    import mitsuba as mi, envquad
    mi.set_variant("scalar_rgb")
    rule = envquad.build(envquad.load_map("sky.exr"), n=256)
    scene = {"type": "scene", "integrator": {"type": "direct"}, ...shapes and sensor...}
    scene.update(envquad.mitsuba.emitters(rule))
    image = mi.render(mi.load_dict(scene))
"""

import math

REC709_LUMINANCE = (0.2126, 0.7152, 0.0722)


def emitters(rule, rule_index=None):
    """The lights of `rule` (an envquad.RuleSet) as a dict of Mitsuba emitter dicts keyed
    `envquad_0000`, `envquad_0001`, ...: `scene_dict.update(emitters(rule))`.

    `rule_index` picks a separate rule of an interleaved rule; by default the lights that
    stand in for the whole map (the composite of an interleaved rule, else the only rule),
    as `envquad export` picks them.
    """
    if rule_index is None:
        lights = rule
    else:
        rules = rule.rules
        if not 0 <= rule_index < len(rules):
            raise ValueError(f"rule_index: {rule_index}: the rule set has {len(rules)} rule(s)")
        lights = rules[rule_index]
    out = {}
    i = 0
    for d, b in zip(lights.directions.tolist(), lights.weights.tolist()):
        if b[0] == 0.0 and b[1] == 0.0 and b[2] == 0.0:
            continue
        # As the export: the direction renormalised (x / |x|, in this order of operations).
        length = math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
        d = [d[0] / length, d[1] / length, d[2] / length]
        lum = REC709_LUMINANCE[0] * b[0] + REC709_LUMINANCE[1] * b[1] + REC709_LUMINANCE[2] * b[2]
        out[f"envquad_{i:04d}"] = {
            "type": "directional",
            "direction": [-d[0], -d[1], -d[2]],
            "irradiance": {"type": "rgb", "value": list(b)},
            "sampling_weight": max(lum, 1e-12),
        }
        i += 1
    return out
