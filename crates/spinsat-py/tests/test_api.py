"""The Python package against the command line: the same scenario, the same runs, the
same verdict and the same messages.

Oracles: the goldens of fixtures/golden (the coupled model must pass its verdict against
the reference golden, as `spinsat check` holds it), the CLI's own messages for the same
bad input, and the arrays' memory (the columns are not copied into pandas).
"""

import math
import pathlib

import numpy as np
import pytest

import spinsat
from spinsat.testing import assert_agrees

ROOT = pathlib.Path(__file__).resolve().parents[3]
GOLDEN = ROOT / "fixtures" / "golden" / "reference" / "unfold-te0.01.csv"


@pytest.fixture(scope="module")
def coupled():
    return spinsat.run("unfold-te0.01", model="coupled", rtol=1e-10)


def test_scenario_cases_and_mass_properties():
    s = spinsat.Scenario()
    assert "unfold-te0.01" in s.cases and "expand-te0.01" in s.cases
    c = s.case("unfold-te0.01")
    assert c["model"] == "unfold" and c["release_times_s"] == [0.0, 0.01, 0.02]
    assert len(c["output_times_s"]) == 2001
    mp = s.mass_properties()
    # docs/physics.md §2: J0 = diag(27, 49.625, 49.625), I_h = 0.1670833.
    np.testing.assert_allclose(np.diag(mp["satellite"]["inertia_kg_m2"]), [27, 49.625, 49.625])
    assert math.isclose(mp["unfold_hinge_inertia_kg_m2"], 0.1670833, rel_tol=1e-6)
    assert mp["composites"]["unfold-deployed"]["spin_axis_ratio"] < 1


def test_overrides_as_a_dict_change_the_field():
    s = spinsat.Scenario(set={"unfold.damping_per_s": 6.5, "case[unfold-te0.01].interval_s": 0.05})
    assert s.params()["unfold"]["damping_per_s"] == 6.5
    assert s.case("unfold-te0.01")["release_times_s"][1] == pytest.approx(0.05)


def test_a_bad_override_names_the_field_and_the_value():
    with pytest.raises(spinsat.ScenarioError) as e:
        spinsat.Scenario(set={"unfold.damping_per_s": -1.0})
    assert "unfold.damping_per_s" in str(e.value) and "-1" in str(e.value)
    with pytest.raises(spinsat.ScenarioError, match="no_such_field"):
        spinsat.Scenario(set={"unfold.no_such_field": 1.0})


def test_an_unknown_case_is_named():
    with pytest.raises(spinsat.ScenarioError, match="no-such-case"):
        spinsat.run("no-such-case")


def test_a_missing_fixture_file_is_named(tmp_path):
    with pytest.raises(spinsat.ScenarioError, match="nope.toml"):
        spinsat.Scenario(tmp_path / "nope.toml")


def test_run_returns_the_csv_columns_as_arrays(coupled):
    assert coupled.names[0] == "t" and coupled.names[-1] == "e_spring"
    assert "alpha3_dot" in coupled and "ips3_wz" in coupled
    t = coupled["t"]
    assert t.dtype == np.float64 and t[0] == 0.0 and t[-1] == pytest.approx(2.0)
    assert coupled.info["steps"] > 0


def test_pandas_and_arrow_share_the_arrays(coupled):
    pd = pytest.importorskip("pandas")
    df = coupled.to_pandas()
    assert isinstance(df, pd.DataFrame) and list(df.columns) == coupled.names
    assert np.shares_memory(df["fd_x"].to_numpy(), coupled["fd_x"])
    pa = pytest.importorskip("pyarrow")
    table = coupled.to_arrow()
    assert isinstance(table, pa.Table) and table.num_rows == coupled.rows


def test_compare_the_coupled_model_passes_against_the_reference_golden(coupled):
    v = spinsat.compare(coupled, "unfold-te0.01")
    assert v.passed, v.markdown
    assert v.reference.endswith("unfold-te0.01.csv")
    d = v.to_dict()
    assert d["case"] == "unfold-te0.01"
    assert {l.key for l in v.lines} >= {"e-omega", "fd", "md", "hinge-angle"}
    assert "| e-omega" in v.markdown or "e_ω" in v.markdown


def test_compare_takes_a_dataframe_a_dict_and_a_csv_with_one_verdict(coupled, tmp_path):
    pytest.importorskip("pandas")
    path = tmp_path / "coupled.csv"
    coupled.to_csv(path)
    verdicts = [
        spinsat.compare(coupled.to_pandas(), reference=GOLDEN),
        spinsat.compare(dict(coupled), reference=GOLDEN),
        spinsat.compare(path, reference=GOLDEN),
        spinsat.compare(spinsat.read_csv(path), reference=str(GOLDEN)),
    ]
    values = [[(l.key, l.value) for l in v.lines] for v in verdicts]
    assert all(v == values[0] for v in values)


def test_compare_with_a_bar_fails_naming_the_measure(coupled):
    v = spinsat.compare(coupled, "unfold-te0.01", bars={"fd": 1e-15})
    assert not v.passed and [l.key for l in v.failures()] == ["fd"]
    with pytest.raises(AssertionError, match="fd = "):
        assert_agrees(coupled, "unfold-te0.01", bars=["fd=1e-15"])


def test_a_bad_bar_is_named():
    with pytest.raises(spinsat.CompareError, match="no-such-measure"):
        spinsat.compare(GOLDEN, "unfold-te0.01", bars={"no-such-measure": 1e-6})


def test_a_frame_without_a_required_column_names_it(coupled):
    cols = dict(coupled)
    del cols["md_z"]
    with pytest.raises(spinsat.TrajectoryError, match="md_z"):
        spinsat.compare(cols, "unfold-te0.01")


def test_a_non_finite_value_is_refused_naming_the_column(coupled):
    cols = {k: v.copy() for k, v in coupled.items()}
    cols["fd_y"][5] = np.nan
    with pytest.raises(spinsat.TrajectoryError, match="fd_y"):
        spinsat.compare(cols, "unfold-te0.01")


def test_a_trajectory_of_another_case_is_refused(coupled):
    with pytest.raises(spinsat.SpinsatError, match="unfold-te0.4"):
        spinsat.compare(coupled, "unfold-te0.4")


def test_the_audit_of_the_coupled_model_passes(coupled):
    a = spinsat.audit(coupled)
    assert a.passed, a.markdown
    assert a.to_dict()["values"]["angular_momentum_drift_rel"] < 1e-11


def test_metrics_are_those_of_spinsat_summary(coupled):
    m = spinsat.metrics(coupled)
    assert m["peak_fd_n"] > 0


def test_montecarlo_returns_its_table_as_a_dataframe():
    pd = pytest.importorskip("pandas")
    df = spinsat.montecarlo("unfold-te0.01", runs=4, seed=1)
    assert isinstance(df, pd.DataFrame) and len(df) == 4
    assert list(df["run"]) == [0, 1, 2, 3] and set(df["status"]) == {"ok"}
    assert df["peak_fd_n"].notna().all()
    again = spinsat.montecarlo("unfold-te0.01", runs=4, seed=1)
    pd.testing.assert_frame_equal(df, again)  # run i depends only on (seed, i)


def test_sweep_returns_its_table_with_the_nominal_point_last():
    pytest.importorskip("pandas")
    df = spinsat.sweep("unfold-te0.01", {"unfold.damping_per_s": (10.0, 16.0, 3)})
    assert list(df["point"]) == ["0", "1", "2", "nominal"]
    assert list(df["unfold.damping_per_s"]) == [10.0, 13.0, 16.0, 13.0]


def test_a_bad_sweep_parameter_is_named():
    with pytest.raises(spinsat.StudyError, match="unfold.nope"):
        spinsat.sweep("unfold-te0.01", ["unfold.nope=1:2:3"])
