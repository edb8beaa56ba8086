"""Shared fixtures of the Python tests: the repository's scenes and the `shade` CLI they are
compared with (`SHADE_CLI`, which .ci/run sets to the release binary it built)."""

import os
import subprocess
from pathlib import Path

import pytest

pytest_plugins = ["pytester"]

REPO = Path(__file__).resolve().parents[2]
SCENES = sorted((REPO / "assets" / "scenes").glob("*.toml"))
BAD = REPO / "tests" / "bad"


@pytest.fixture(scope="session")
def cli():
    """A function running the `shade` CLI named by SHADE_CLI: its CompletedProcess."""
    path = os.environ.get("SHADE_CLI")
    if not path:
        if os.environ.get("CI"):
            pytest.fail("SHADE_CLI is unset under CI: .ci/run must point it at the shade binary")
        pytest.skip("SHADE_CLI is unset: set it to a built `shade` binary to compare with the CLI")

    def run(*args, cwd=None):
        return subprocess.run(
            [path, *map(str, args)], capture_output=True, text=True, cwd=cwd, timeout=300
        )

    return run
