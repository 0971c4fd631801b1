"""The notebook 08 explorer: its compute agrees with ctrlnb.arm and reacts to every control."""

import numpy as np
import pytest

from ctrlnb.explorers.arm import CONTROLLERS, LIMIT, compute, explorer


@pytest.mark.parametrize("name", CONTROLLERS)
def test_payload_worsens_tracking(name):
    exact = compute(name, 100.0, 20.0, 50.0, 5.0, 0.0, False)
    heavy = compute(name, 100.0, 20.0, 50.0, 5.0, 80.0, False)
    assert "warning" not in exact and not exact["result"].diverged
    assert heavy["rms"] > exact["rms"]


def test_slotine_li_and_passivity_agree():
    a = compute("Slotine-Li", 100.0, 20.0, 50.0, 5.0, 30.0, False)
    b = compute("passivity-based", 100.0, 20.0, 50.0, 5.0, 30.0, False)
    np.testing.assert_allclose(a["result"].q, b["result"].q, atol=1e-9)


def test_saturation_limits_the_torque():
    d = compute("computed torque PD", 400.0, 40.0, 50.0, 5.0, 0.0, True)
    assert np.all(np.abs(d["result"].tau) <= np.array(LIMIT) + 1e-12)
    assert d["peak_torque"] == pytest.approx(LIMIT[0])


def test_routh_violation_is_a_banner_not_an_error():
    ex = explorer(controller="computed torque PID")
    ex.set(Kp=10.0, Kd=2.0, Ki=500.0)
    assert ex.last_error is None
    assert "Routh fails: Kd Kp = 20 <= Ki = 500" in ex.banner
    ex.set(Ki=10.0)
    assert ex.banner == ""
