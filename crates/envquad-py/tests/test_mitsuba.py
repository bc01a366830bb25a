"""envquad.mitsuba.emitters maps lights as `envquad export --to mitsuba-py` does."""

import numpy as np
import pytest

import envquad
import envquad.mitsuba


def exported_emitters(rule, **kw):
    ns = {}
    exec(envquad.export(rule, to="mitsuba-py", **kw), ns)
    return ns["emitters"]()


def a_rule(**kw):
    a = np.full((32, 64, 3), 0.25, np.float32)
    a[6, 10] = (400.0, 300.0, 100.0)
    a[:, :, 2] *= 2
    return envquad.build(envquad.EnvMap.from_array(a), **kw)


def test_emitters_equal_the_export():
    r = a_rule(n=20)
    mine = envquad.mitsuba.emitters(r)
    assert len(mine) == 20
    assert mine == exported_emitters(r)


def test_emitters_of_an_interleaved_rule():
    r = a_rule(n=6, method="interleaved", m=3)
    assert envquad.mitsuba.emitters(r) == exported_emitters(r)
    assert envquad.mitsuba.emitters(r, rule_index=2) == exported_emitters(r, rule_index=2)
    with pytest.raises(ValueError, match="rule_index"):
        envquad.mitsuba.emitters(r, rule_index=3)


def test_loads_in_mitsuba():
    mi = pytest.importorskip("mitsuba", reason="mitsuba is not installed (pip install mitsuba; .ci/consumers has it)")
    mi.set_variant("scalar_rgb")
    r = a_rule(n=8)
    scene = {"type": "scene", "integrator": {"type": "direct"}}
    scene.update(envquad.mitsuba.emitters(r))
    scene["sphere"] = {"type": "sphere", "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": 1.0}}}
    scene["sensor"] = {"type": "perspective", "to_world": mi.ScalarTransform4f().look_at(origin=[0, 0, 5], target=[0, 0, 0], up=[0, 1, 0]), "film": {"type": "hdrfilm", "width": 16, "height": 16}}
    img = np.array(mi.render(mi.load_dict(scene), spp=4))
    assert np.isfinite(img).all() and img.max() > 0
