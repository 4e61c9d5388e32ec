"""Shared fixtures: the repository root and the built `rdw` binary (the CLI the package must
agree with)."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def rdw_bin() -> str:
    """`$RDW_BIN`, else `$CARGO_TARGET_DIR/release/rdw`, else `target/release/rdw`, else `rdw`
    on the PATH. `cargo xtask test` sets RDW_BIN."""
    cands = [os.environ.get("RDW_BIN")]
    if os.environ.get("CARGO_TARGET_DIR"):
        cands.append(str(Path(os.environ["CARGO_TARGET_DIR"]) / "release" / "rdw"))
    cands += [str(ROOT / "target" / "release" / "rdw"), shutil.which("rdw")]
    for c in cands:
        if c and Path(c).is_file():
            return c
    pytest.fail("no rdw binary: build it (cargo build --release -p rdw) or set RDW_BIN")


def fnv1a(data: bytes, h: int = 0xCBF29CE484222325) -> int:
    """FNV-1a 64, as `_rdw.env_fingerprint` hashes."""
    for b in data:
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h
