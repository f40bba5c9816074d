"""Fixtures of the Python module's tests (tests/run runs them after ctest, with PYTHONPATH set).

The session runs the quickstart, blocks and a small fig4 pipeline with the built `explica` into
one temporary folder, so every record type the pipelines write is there to read, and the CLI's
answers are compared with the module's on the same files.  EXPLICA_BUILD_DIR names the build
folder (default: build/ of this checkout).
"""
import json
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("EXPLICA_BUILD_DIR", REPO / "build"))
EXPLICA = BUILD / "explica"

# Smaller than the pipelines' defaults, so the session stays within a few seconds of CPU: the
# code paths are the same, only the counts shrink.
QUICKSTART_SETS = ["train_problems.count=60", "test_problems.count=20"]
FIG4_SETS = ["train_problems.count=60", "candidates_*.count=40"]


def cli(*args, check=True, input=None):
    """Runs the built explica; returns the CompletedProcess (text)."""
    return subprocess.run([str(EXPLICA), *map(str, args)], capture_output=True, text=True, check=check,
                          input=input, cwd=REPO)


def records_cat(path):
    return [json.loads(line) for line in cli("records", "cat", path).stdout.splitlines()]


def run_pipeline(name, out, sets):
    args = ["run", name, "--out", out]
    for s in sets:
        args += ["--set", s]
    cli(*args)
    return out


@pytest.fixture(scope="session")
def runs(tmp_path_factory):
    if not EXPLICA.exists():
        pytest.fail(f"{EXPLICA} is missing: build the explica target first")
    root = tmp_path_factory.mktemp("runs")
    return {
        "quickstart": run_pipeline("quickstart", root / "quickstart", QUICKSTART_SETS),
        "blocks": run_pipeline("blocks", root / "blocks", []),
        "fig4": run_pipeline("fig4", root / "fig4", FIG4_SETS),
        "root": root,
    }
