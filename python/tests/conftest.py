"""Shared fixtures of the Python tests: the source tree, the command line of the same build, and
running it. The package under test is the one on sys.path (ctest puts build/python first)."""

import os
import subprocess
from pathlib import Path

import pytest
from hypothesis import settings

# No example database in the source tree: every run draws afresh (from hypothesis' seed).
settings.register_profile("twip", database=None)
settings.load_profile("twip")

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"


def cli_path() -> Path:
    p = os.environ.get("TWIP_CLI")
    return Path(p) if p else ROOT / "build" / "twip"


@pytest.fixture(scope="session")
def cli():
    """run(*args) -> CompletedProcess of the twip command line (text, not checked)."""
    exe = cli_path()
    if not exe.exists():
        pytest.skip(f"no twip command line at {exe} (set TWIP_CLI)")

    def run(*args, cwd=None):
        return subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True,
                              cwd=cwd)

    return run


def read_csv(path: Path):
    """(header cells, rows of floats) of a time-series CSV; float() of the shortest round-trip
    text gives back the exact double."""
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    rows = [[float(v) for v in line.split(",")] for line in lines[1:]]
    return header, rows
