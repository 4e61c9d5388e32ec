"""`rdw.Session`: the driven core fed a head track from Python gives the gains and resets of
the C ABI (`librdw_ffi`, through ctypes) bit for bit, its log holds what `update` returned,
and `rdw replay-session` replays the log exactly."""

from __future__ import annotations

import ctypes
import json
import math
import os
import subprocess
from pathlib import Path

import pytest

import rdw

# The user-study room, where the committed head track was walked (tests/data/README.md).
ROOM = (Path(__file__).resolve().parents[3] / "rooms" / "user-study.toml").read_text()


def track(root: Path) -> list[tuple[float, float, float, float]]:
    """The committed head track (`$RDW_HEAD_TRACK`, else tests/data/head-track.csv)."""
    p = Path(os.environ.get("RDW_HEAD_TRACK", root / "tests" / "data" / "head-track.csv"))
    rows = []
    for line in p.read_text().splitlines()[1:]:
        t, x, z, yaw = line.split(",")
        rows.append((float(t), float(x), float(z), float(yaw)))
    return rows


class _Frame(ctypes.Structure):
    _fields_ = [
        ("t", ctypes.c_double),
        ("decision", ctypes.c_int32),
        ("reset", ctypes.c_int32),
        ("translation_gain", ctypes.c_float),
        ("curvature_gain", ctypes.c_float),
        ("rotation_gain", ctypes.c_float),
        ("reset_target", ctypes.c_float),
        ("reset_turn", ctypes.c_float),
        ("delta", ctypes.c_float * 5),
        ("world", ctypes.c_float * 3),
        ("virt", ctypes.c_float * 3),
    ]


def f32(v: float) -> float:
    return ctypes.c_float(v).value


def test_session_matches_the_c_abi_and_its_log(root):
    poses = track(root)
    s = rdw.Session(ROOM, "heuristic")
    frames = [s.update(*p) for p in poses]
    c = s.counts()
    assert c["resets"] > 0, c
    assert sum(f["reset"] == "due" for f in frames) == c["resets"]
    log = json.loads(s.log(json=True))
    assert log["format"] == "rdw-session/1"
    assert len(log["rows"]) == len(frames)
    for row, f in zip(log["rows"], frames):
        lf = row["frame"]
        # The log writes each f32 as its shortest decimal: read back as f32, the same bits.
        assert f32(lf["gains"]["translation"]) == f["translation"]
        assert f32(lf["gains"]["curvature"]) == f["curvature"]
        assert lf["reset"] == f["reset"]
    assert s.log(json=False).startswith("# rdw-session/1")

    lib_path = os.environ.get("RDW_FFI_LIB")
    if not lib_path:
        pytest.skip("RDW_FFI_LIB unset: the C ABI comparison runs under cargo xtask test")
    lib = ctypes.CDLL(lib_path)
    lib.rdw_session_new.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_void_p, ctypes.c_size_t,
                                    ctypes.c_void_p, ctypes.POINTER(ctypes.c_uint64)]
    lib.rdw_update.argtypes = [ctypes.c_uint64, ctypes.c_double, ctypes.c_float, ctypes.c_float,
                               ctypes.c_float, ctypes.POINTER(_Frame)]
    lib.rdw_session_free.argtypes = [ctypes.c_uint64]
    h = ctypes.c_uint64()
    assert lib.rdw_session_new(ROOM.encode(), b"heuristic", None, 0, None, ctypes.byref(h)) == 0
    cf = _Frame()
    for p, f in zip(poses, frames):
        assert lib.rdw_update(h, p[0], p[1], p[2], p[3], ctypes.byref(cf)) == 0
        assert (cf.translation_gain, cf.curvature_gain, cf.rotation_gain) == (
            f["translation"], f["curvature"], f["rotation"]), p
        assert cf.reset == ["none", "due", "turning", "done"].index(f["reset"]), p
        if f["reset_target"] is None:
            assert math.isnan(cf.reset_target)
        else:
            assert cf.reset_target == f32(f["reset_target"])
    assert lib.rdw_session_free(h) == 0


def test_session_refuses_bad_input_naming_the_field():
    with pytest.raises(ValueError, match="room file"):
        rdw.Session("[room\nwidth = ")
    with pytest.raises(ValueError, match="no-such"):
        rdw.Session("", "no-such")
    with pytest.raises(ValueError, match="thresholds"):
        rdw.Session("", "heuristic", thresholds="nobody-2030")
    s = rdw.Session()
    s.update(0.0, 0.0, 0.0, 1.5)
    with pytest.raises(ValueError, match="^x: "):
        s.update(0.1, float("nan"), 0.0, 1.5)
    with pytest.raises(ValueError, match="^t: "):
        s.update(1e6, 0.0, 0.0, 1.5)


def test_the_cli_replays_the_sessions_log(root, rdw_bin, tmp_path):
    s = rdw.Session(ROOM, "heuristic")
    for p in track(root)[: 10 * 90]:
        s.update(*p)
    good = tmp_path / "session.json"
    good.write_text(s.log(json=True))
    assert subprocess.run([rdw_bin, "replay-session", str(good)]).returncode == 0
    log = json.loads(good.read_text())
    row = next(r for r in reversed(log["rows"]) if r["frame"]["decision"] == "walk")
    row["frame"]["gains"]["translation"] += 1e-3
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(log))
    assert subprocess.run([rdw_bin, "replay-session", str(bad)]).returncode == 2
