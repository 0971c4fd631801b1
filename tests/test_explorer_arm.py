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


def test_another_arm_reference_horizon_and_limit():
    from ctrlnb.arm import Quintic, TwoLinkArm, computed_torque, simulate
    from ctrlnb.errors import ControlInputError
    from ctrlnb.widgets import sweep

    heavy = TwoLinkArm.uniform_rods(m2=3.0, l2=0.8)
    ref = Quintic([0, 0], [1.0, -0.5], duration=2.0)
    t = np.linspace(0.0, 3.0, 151)
    ex = explorer(arm=heavy, reference=ref, t=t, limit=[60.0, 4.0], saturate=True)
    res = ex.data["result"]
    q0 = ref(0.0)[0] + np.array([0.2, -0.2])
    expected = simulate(heavy, computed_torque(heavy, 100.0, 20.0, limit=[60.0, 4.0]), ref, t,
                        q0, [0, 0], rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(res.q, expected.q, atol=1e-9)        # that arm, not the default
    assert res.t[-1] == 3.0 and np.max(np.abs(res.tau[:, 1])) == pytest.approx(4.0)
    shown = [(j, sign, line.get_ydata()[0]) for line, j, sign in ex.artists["limits"]
             if line.get_visible()]
    assert shown and all(y == sign * [60.0, 4.0][j] for j, sign, y in shown)
    assert all(r.error is None for r in sweep(ex))
    with pytest.raises(ControlInputError, match="arm must be a TwoLinkArm"):
        explorer(arm="heavy")
    with pytest.raises(ControlInputError, match="t must be increasing"):
        explorer(t=[0.0, 2.0, 1.0])
    with pytest.raises(ControlInputError, match=r"the saturate toggle.s two torque limits.*"
                                                r"None keeps \(25\.0, 8\.0\)"):
        explorer(limit=[-1.0, 2.0])


# From a second mutation review (what students see): each test below catches a slip in a
# readout, a title, a control or the handout builder that the tests above let through

def test_the_readout_shows_the_rms_and_the_peak_error_each_in_its_place():
    # an unmodelled payload leaves an error; its RMS is smaller than its peak
    d = compute("Slotine-Li", 100.0, 20.0, 50.0, 5.0, 50.0, False)
    e = d["result"].e
    rms, peak = float(np.sqrt(np.mean(e**2))), float(np.max(np.abs(e)))
    assert rms < peak
    assert f"RMS error {rms:.2e} rad, peak |e| {peak:.2e} rad" in d["text"]


def test_a_start_in_degrees_is_warned_about_once_when_the_explorer_is_made():
    # explorer(q0=[45, 30]) ran on 45 rad and showed an RMS error of 6.2 rad, without a word
    with pytest.warns(UserWarning, match=r"q0 reaches 45 rad.*np\.radians") as seen:
        explorer(q0=[45, 30])
    assert len([w for w in seen if "more than a full turn" in str(w.message)]) == 1
