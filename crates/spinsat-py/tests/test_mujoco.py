"""An outside simulator judged by the harness: model U written in MuJoCo
(examples/python/mujoco_model_u.py, from docs/physics.md) against the reference goldens.

The oracle is the rapier reference golden of the case at the default bars of model U
(NRMSE 1e-6 of e_ω, F_d, M_d; max |Δα| 1e-6 rad). The same model with its hinge damper
1 % off must fail, and the verdict must name the measures over their bars.
"""

import pathlib
import sys

import pytest
from conftest import need

mujoco = need("mujoco")

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[3] / "examples" / "python"))
import mujoco_model_u
import spinsat
from spinsat.testing import assert_agrees


@pytest.mark.parametrize("case", ["unfold-te0.01", "unfold-te0.4", "unfold-stuck3"])
def test_mujoco_model_u_agrees_with_the_reference(case):
    df = mujoco_model_u.simulate(case)
    v = assert_agrees(df, case, label="MuJoCo")
    print(f"\n{case}: MuJoCo against the reference golden\n\n{v.markdown}")
    assert {l.key for l in v.lines if l.bar is not None} >= {"e-omega", "fd", "md", "hinge-angle"}


def test_mujoco_model_u_with_a_1_percent_damper_error_fails_naming_the_measure():
    df = mujoco_model_u.simulate("unfold-te0.01", damping_scale=1.01)
    with pytest.raises(AssertionError) as e:
        assert_agrees(df, "unfold-te0.01", label="MuJoCo, damper +1 %")
    message = str(e.value)
    print(f"\nunfold-te0.01: MuJoCo with the hinge damper 1 % off\n\n{message}")
    v = spinsat.compare(df, "unfold-te0.01")
    failed = {l.key for l in v.failures()}
    assert failed, "a 1 % damper error must fail the verdict"
    for key in failed:
        assert key in message
    assert "| FAIL" in message or "FAIL" in message
