"""A rule built through Python is the CLI's rule, bit for bit (timing statistics aside)."""

import json
import subprocess

import numpy as np
import pytest

import envquad

TIMINGS = {"build_seconds", "prepare_seconds"}


def without_timings(text):
    doc = json.loads(text)

    def strip(stats):
        return {k: v for k, v in stats.items() if not k.endswith("_seconds") and k not in TIMINGS}

    doc["stats"] = strip(doc.get("stats", {}))
    for k, v in list(doc["stats"].items()):
        if isinstance(v, dict):
            doc["stats"][k] = strip(v)
    return doc


def compare(cli, tmp_path, map_path, cli_args, **kw):
    out = tmp_path / "cli.json"
    subprocess.run([str(cli), "build", str(map_path), "-o", str(out), "-q", *cli_args], check=True)
    py = tmp_path / "py.json"
    envquad.build(envquad.load_map(str(map_path)), **kw).save(py)
    a, b = without_timings(out.read_text()), without_timings(py.read_text())
    assert a == b
    # The lights themselves, as text: the same decimal digits.
    assert json.dumps(a["rules"]) == json.dumps(b["rules"])


@pytest.mark.parametrize(
    "cli_args, kw",
    [
        (["-n", "24"], {"n": 24}),
        (["-n", "12", "--method", "interleaved", "-m", "3"], {"n": 12, "method": "interleaved", "m": 3}),
        (["-n", "16", "--method", "median-cut"], {"n": 16, "method": "median-cut"}),
        (["-n", "16", "--method", "lloyd", "--seed", "5"], {"n": 16, "method": "lloyd", "seed": 5}),
    ],
)
def test_same_rule_as_the_cli_on_a_synthetic_map(cli, tmp_path, cli_args, kw):
    rng = np.random.default_rng(1)
    a = rng.random((64, 128, 3), dtype=np.float32)
    a[10, 40] = 300.0
    p = tmp_path / "sky.exr"
    envquad.EnvMap.from_array(a).save(p)
    compare(cli, tmp_path, p, cli_args, **kw)


@pytest.mark.parametrize("n", [64, 256])
def test_same_rule_as_the_cli_on_a_shared_map(cli, shared, tmp_path, n):
    compare(cli, tmp_path, shared("hdri/rooitou_park_1k.hdr"), ["-n", str(n)], n=n)
