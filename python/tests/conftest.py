"""Shared helpers of the Python tests: the repository root, the braidworm
binary that `cargo build --release` made (for comparisons with the CLI),
and whether a GPU test may skip (BRAIDWORM_REQUIRE_GPU=1: it may not)."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def braidworm_bin():
    exe = pathlib.Path(os.environ.get("BRAIDWORM_BIN", ROOT / "target" / "release" / "braidworm"))
    if not exe.exists():
        subprocess.run(["cargo", "build", "--release", "--bin", "braidworm"], cwd=ROOT, check=True)
    return exe


def gpu_required():
    return os.environ.get("BRAIDWORM_REQUIRE_GPU") == "1"
