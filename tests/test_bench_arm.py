"""benchmarks/bench_arm.py: python-control's side of the comparison runs the same closed loop as
ctrlnb.arm.simulate, with the bare law and reference (no checks of a direct call on either side)."""

from __future__ import annotations

import numpy as np
import pytest

from benchmarks import bench_arm
from ctrlnb.arm import JointSinusoid
from ctrlnb.arm.simulation import _closed_loop


def test_the_python_control_loop_is_ctrlnbs_closed_loop():
    arm, ctl, ref, _, _ = bench_arm._setup()
    _, updfcn = bench_arm.python_control_system(arm, ctl, ref)
    ours = _closed_loop(arm, ctl, ref, 1e4)
    rng = np.random.default_rng(7)
    for t in (0.0, 0.37, 2.5, 9.9):
        x = rng.uniform(-1.0, 1.0, 4)
        np.testing.assert_allclose(updfcn(t, x, None, None), ours(x, t), rtol=1e-11, atol=1e-11)


def test_the_python_control_loop_does_not_call_the_checked_reference(monkeypatch):
    # ctrlnb's loop inlines the sinusoid; the baseline must not pay for JointSinusoid.__call__'s
    # time checks on every right-hand side evaluation either (they were half its cost)
    arm, ctl, ref, _, _ = bench_arm._setup()
    expected = np.concatenate(ref(1.3))
    _, updfcn = bench_arm.python_control_system(arm, ctl, ref)

    def refuse(self, t):
        raise AssertionError("the benchmark's python-control loop called JointSinusoid(t)")

    monkeypatch.setattr(JointSinusoid, "__call__", refuse)
    x = np.concatenate([expected[:2], expected[2:4]])        # on the trajectory
    dx = updfcn(1.3, x, None, None)
    np.testing.assert_allclose(dx[2:], expected[4:], rtol=1e-10, atol=1e-10)  # q'' = q_d''


def test_another_reference_is_refused():
    arm, ctl, _, _, _ = bench_arm._setup()
    with pytest.raises(TypeError, match="JointSinusoid"):
        bench_arm.python_control_system(arm, ctl, lambda t: (np.zeros(2),) * 3)


def test_an_arm_explorer_that_does_not_import_fails_the_benchmark(monkeypatch, tmp_path):
    # it once returned None ("not available"): the 08 goal's row left out, and no FAIL
    from ctrlnb import explorers

    (tmp_path / "broken_arm_explorer_for_bench.py").write_text("import no_such_module_at_all\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setitem(explorers.REGISTRY, "08-two-link-tracking",
                        "broken_arm_explorer_for_bench:explorer")
    with pytest.raises(ModuleNotFoundError, match="no_such_module_at_all"):
        bench_arm.explorer_timing(quick=True)
