"""Shared helpers of the Python tests: where the real data and the CLI binary are.

Real data: `$ENVQUAD_SHARED_DATA`, else `../shared/data` beside the checkout (as the Rust
tests' envquad-testdata). A test whose data is missing is skipped with the path in its
reason (pytest -rs prints it) and recorded in target/release/real-data-skips/, which
scripts/test counts with the Rust tests' skips.
"""

import os
import pathlib

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]


def shared_data_dir():
    env = os.environ.get("ENVQUAD_SHARED_DATA")
    return pathlib.Path(env) if env else REPO.parent / "shared" / "data"


def _record_skip(test, path):
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    skips = target / "release" / "real-data-skips"
    try:
        skips.mkdir(parents=True, exist_ok=True)
        with open(skips / "python.txt", "a") as f:
            f.write(f"python:{test}\n")
    except OSError:
        pass


@pytest.fixture
def shared(request):
    """shared("hdri/x.hdr") -> the path, or skips the test visibly when it is missing."""

    def get(rel):
        p = shared_data_dir() / rel
        if not p.exists():
            _record_skip(request.node.nodeid, p)
            pytest.skip(f"real data not found: {p} (set ENVQUAD_SHARED_DATA)")
        return p

    return get


@pytest.fixture
def cli():
    """The envquad binary ($ENVQUAD_BIN, else target/release/envquad), or a skip."""
    p = pathlib.Path(os.environ.get("ENVQUAD_BIN", REPO / "target" / "release" / "envquad"))
    if not p.exists():
        pytest.skip(f"the CLI binary {p} is not built (cargo build --release)")
    return p
