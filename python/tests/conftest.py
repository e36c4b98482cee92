"""Shared set-up of the Python tests: the CLI they compare with, the source tree, temporary folders.

CTest passes HINFLOW_CLI (the built executable) and HINFLOW_SOURCE_DIR; PYTHONPATH points at
build/python, where the package is assembled.
"""
import json
import os
import subprocess
from pathlib import Path

import pytest

SRC = Path(os.environ.get("HINFLOW_SOURCE_DIR", Path(__file__).resolve().parents[2]))
CLI = os.environ.get("HINFLOW_CLI", str(SRC / "build" / "hinflow"))
EXAMPLES = SRC / "examples"


def run_cli(*args, check=True):
    """Runs the hinflow executable; returns the CompletedProcess (text)."""
    env = dict(os.environ, HINFLOW_QUIET="1")
    r = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, env=env)
    if check and r.returncode != 0:
        raise AssertionError(f"hinflow {' '.join(map(str, args))}: exit {r.returncode}\n{r.stderr}")
    return r


def cli_json(*args):
    return json.loads(run_cli(*args, "--json").stdout)


@pytest.fixture
def tmp(tmp_path):
    return tmp_path
