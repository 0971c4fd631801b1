"""``import ctrlnb``: light (no sympy, ipywidgets or nbconvert), yet every subpackage the docs
write as ``ctrlnb.<name>.<function>`` is there when first named, and a misspelt name is met
with the nearest one."""
from __future__ import annotations

import subprocess
import sys

import pytest

import ctrlnb


def test_the_subpackages_load_on_first_use_and_not_before():
    code = ("import sys, ctrlnb\n"
            "heavy = ('sympy', 'ipywidgets', 'nbconvert', 'ctrlnb.arm', 'ctrlnb.explorers')\n"
            "print(sorted(m for m in heavy if m in sys.modules))\n"
            "A, B = ctrlnb.symbolic.companion_plant(6, 11, 6)\n"
            "print(ctrlnb.explorers.loop_stability.__module__, 'sympy' in sys.modules)\n"
            "print(ctrlnb.arm.TwoLinkArm.__name__, ctrlnb.tools.__name__)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.splitlines()
    assert out == ["[]", "ctrlnb.explorers True", "TwoLinkArm ctrlnb.tools"]


@pytest.mark.parametrize(("name", "near"), [("simulate_feedbak", "simulate_feedback"),
                                            ("symbolc", "symbolic"), ("Acker", "acker")])
def test_a_misspelt_name_is_an_attribute_error_with_the_nearest(name, near):
    with pytest.raises(AttributeError, match=f"no attribute '{name}'; did you mean "
                                             f"ctrlnb.{near}\\?"):
        getattr(ctrlnb, name)


def test_an_unknown_name_is_still_just_missing():
    assert not hasattr(ctrlnb, "__wrapped__") and not hasattr(ctrlnb, "zzz_qqq")
    with pytest.raises(AttributeError, match=r"^module 'ctrlnb' has no attribute 'zzz_qqq'$"):
        _ = ctrlnb.zzz_qqq
