"""Shared fixtures: the repository's reference tables and the ``elastica``
command line (the tests compare the package with both)."""

from __future__ import annotations

import csv
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]


def cli_path() -> str:
    """The ``elastica`` binary: $ELASTICA, else the repository's release
    or debug build, else one on PATH."""
    env = os.environ.get("ELASTICA")
    if env:
        return env
    for p in (REPO / "target/release/elastica", REPO / "target/debug/elastica"):
        if p.exists():
            return str(p)
    found = shutil.which("elastica")
    if found:
        return found
    raise RuntimeError("no elastica binary: build it (cargo build --release -p "
                       "elastica-host) or set ELASTICA to its path")


@pytest.fixture(scope="session")
def cli() -> str:
    return cli_path()


def run_cli(cli: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([cli, *args], capture_output=True, text=True, timeout=120)


def read_table(name: str):
    """A committed mpmath table of core/tests/data as a dict of columns
    (numbers as float64 arrays, other columns as lists)."""
    path = REPO / "core/tests/data" / name
    with open(path) as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    head, body = rows[0], rows[1:]
    cols = {}
    for i, h in enumerate(head):
        vals = [r[i] for r in body]
        try:
            cols[h] = np.array([float(v) for v in vals])
        except ValueError:
            cols[h] = vals
    return cols


@pytest.fixture(scope="session")
def scale_table():
    t = read_table("scale_reference.csv")
    kind = np.array(t["kind"])
    return {k: (v[kind == "eq"] if isinstance(v, np.ndarray) else v) for k, v in t.items()}, \
        {k: (v[kind == "min"] if isinstance(v, np.ndarray) else v) for k, v in t.items()}
