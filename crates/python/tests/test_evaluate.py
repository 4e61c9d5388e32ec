"""rdw.evaluate() equals `rdw eval --json` (the built binary) on the same scenario; the
suite from Python equals `rdw suite run`'s results.json."""

from __future__ import annotations

import json
import subprocess

import pytest

import rdw


def cli_json(rdw_bin, root, *args):
    out = subprocess.run([rdw_bin, "eval", "--json", *args], cwd=root, check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def same(a, b):
    a, b = dict(a), dict(b)
    assert isinstance(a.pop("seconds"), float) and isinstance(b.pop("seconds"), float)
    assert a == b


@pytest.mark.parametrize(
    "flags, call",
    [
        (["--steps", "30000", "--seed", "3"], dict(steps=30000, seed=3)),
        (["--steps", "20000", "--seed", "4", "--controller", "arc", "--obstacles", "2"],
         dict(scenario={"obstacles": 2}, controller="arc", steps=20000, seed=4)),
        (["--steps", "20000", "--room", "L", "--curvature", "s2o", "--reset", "r2g", "--path", "office"],
         dict(scenario={"room": "L", "path": "office"}, curvature="s2o", reset="r2g", steps=20000)),
    ],
)
def test_evaluate_equals_cli(rdw_bin, root, flags, call):
    same(rdw.evaluate(**call), cli_json(rdw_bin, root, *flags))


@pytest.mark.parametrize("name", ["paper-3obst-t2c", "maze-arc-turns", "l-room-apf-r2g"])
def test_evaluate_scenario_file_equals_cli(rdw_bin, root, name):
    f = root / "tests" / "scenarios" / f"{name}.toml"
    same(rdw.evaluate(f), cli_json(rdw_bin, root, "--scenario", str(f)))


def test_evaluate_rl_model_equals_cli(rdw_bin, root):
    m = str(root / "models" / "rl-curvature.onnx")
    same(rdw.evaluate(None, curvature=f"rl:{m}", steps=5000, seed=2),
         cli_json(rdw_bin, root, "--curvature", f"rl:{m}", "--steps", "5000", "--seed", "2"))


def test_evaluate_bad_input():
    with pytest.raises(ValueError, match="controller"):
        rdw.evaluate(None, controller="no-such-controller", steps=10)
    with pytest.raises(ValueError, match="seed"):
        rdw.evaluate(None, seed=-1)


SUITE_KEYS = ("controllers", "cells", "overall", "families", "cell_stats", "runs")


def test_suite_equals_cli(rdw_bin, root, tmp_path):
    subprocess.run([rdw_bin, "suite", "run", "--suite", "suites/rdw-2027.toml", "--quick", "--controllers", "arc",
                    "--out", str(tmp_path)],
                   cwd=root, check=True, capture_output=True)
    cli = json.loads((tmp_path / "results.json").read_text())
    py = rdw.suite(root / "suites" / "rdw-2027.toml", controllers="arc", quick=True)
    assert len(py["runs"]) == len(cli["runs"]) > 50
    for k in SUITE_KEYS:
        assert py[k] == cli[k], k
    assert py["provenance"]["suite_sha256"] == cli["provenance"]["suite_sha256"]
    assert py["provenance"]["binary_sha256"] == rdw.build_id()


def test_suite_results_refuses_foreign_or_missing_runs(root):
    path = root / "suites" / "rdw-2027.toml"
    jobs = rdw._rdw.suite_jobs(str(path), "arc", True)
    runs = rdw._rdw.suite_walk(str(path), jobs[:3])
    with pytest.raises(ValueError, match="runs"):
        rdw.suite_results(path, runs, controllers="arc", quick=True)
    with pytest.raises(ValueError, match="jobs"):
        rdw._rdw.suite_walk(str(path), [(999, 0, 0)])
