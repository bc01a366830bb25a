"""Nothing crashes the interpreter: bad calls raise Python exceptions, and a panic, were one
to happen, would be a RuntimeError (errors.rs). Run in a child interpreter so that a crash
shows as its exit status instead of ending the test run."""

import subprocess
import sys
import textwrap

SCRIPT = textwrap.dedent(
    r"""
    import numpy as np, envquad
    ok = 0
    def expect(f, *a, **k):
        global ok
        try:
            f(*a, **k)
        except (ValueError, OSError, OverflowError, TypeError) as e:
            ok += 1
        else:
            raise SystemExit(f"no error from {f.__name__}{a}{k}")
    m = envquad.EnvMap.from_array(np.ones((32, 64, 3), np.float32))
    expect(envquad.EnvMap.from_array, np.zeros((0, 0, 3), np.float32))
    expect(envquad.EnvMap.from_array, np.zeros((1, 3, 3), np.float32))
    expect(envquad.EnvMap.from_array, np.zeros((6, 2, 3), np.float32), projection="cube")
    expect(envquad.build, envquad.EnvMap.from_array(np.zeros((32, 64, 3), np.float32)), n=4)
    expect(envquad.build, m, n=10**7)
    expect(envquad.build, m, n=4, threads=0)
    expect(envquad.build, m, n=4, threshold_deg=-1)
    expect(envquad.build, m, n=4, method="interleaved", m=0)
    expect(envquad.build, m, n=4, method="interleaved", alpha=10.0)
    expect(envquad.build, m, n=4, norm="l2")
    expect(envquad.convert, m, "latlong", 0)
    expect(envquad.convert, m, "latlong", 10**9)
    expect(envquad.evaluate, m, envquad.build(m, n=4), normals=0)
    expect(envquad.evaluate, envquad.EnvMap.from_array(np.ones((64, 128, 3), np.float32)), envquad.build(m, n=4))
    expect(envquad.render, m, "/nonexistent.obj")
    expect(envquad.export, envquad.build(m, n=4), to="pbrt", rule_index=5)
    expect(envquad.RuleSet.from_json, '{"format": "envquad-rule", "version": 1, "rules": [[]]}')
    expect(envquad.RuleSet.from_json, "\x00" * 10)
    expect(envquad.load_map, "/")
    print("ok", ok)
    """
)


def test_bad_calls_raise_and_the_interpreter_survives():
    p = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr + p.stdout
    assert p.stdout.startswith("ok "), p.stdout
