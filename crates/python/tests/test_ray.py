"""Suite cells as Ray tasks on a local instance of two workers reproduce the in-process
suite's numbers exactly (results.json minus the provenance's wall time and command)."""

from __future__ import annotations

import pytest

ray = pytest.importorskip("ray", reason="ray is not installed (pip install 'ray[default]'; cargo xtask test installs it)")

import rdw  # noqa: E402
import rdw.ray  # noqa: E402

from test_evaluate import SUITE_KEYS  # noqa: E402


def test_ray_suite_equals_local(root):
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        assert ray.cluster_resources()["CPU"] == 2
        path = root / "suites" / "rdw-2027.toml"
        local = rdw.suite(path, controllers="arc", quick=True)
        # An uneven split over more tasks than workers: the merge must not depend on it.
        remote = rdw.ray.suite(path, controllers="arc", quick=True, tasks=7)
        for k in SUITE_KEYS:
            assert remote[k] == local[k], k
        assert remote["provenance"]["binary_sha256"] == local["provenance"]["binary_sha256"]
    finally:
        ray.shutdown()
