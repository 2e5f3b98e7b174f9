"""The Python package against the command line: the same scenario, the same runs, the
same verdict and the same messages.

Oracles, none of them this package's own output: the command line built from the same
repository (`spinsat run`, `spinsat compare --format json`, its `error:` lines for the same
bad input), the committed goldens of fixtures/golden (the analytic golden the coupled run
must reproduce within 1e-9, the reference golden it must pass its verdict against, as
`spinsat check` holds it), docs/physics.md's closed-form numbers, and the arrays' memory
(the columns are not copied into pandas).
"""

import math
import time

import numpy as np
import pytest
import spinsat
from conftest import GOLDEN, cli_error, cli_json, need
from spinsat.testing import assert_agrees

REFERENCE = GOLDEN / "reference" / "unfold-te0.01.csv"


@pytest.fixture(scope="module")
def coupled():
    return spinsat.run("unfold-te0.01", model="coupled")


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
    pd = need("pandas")
    df = coupled.to_pandas()
    assert isinstance(df, pd.DataFrame) and list(df.columns) == coupled.names
    assert np.shares_memory(df["fd_x"].to_numpy(), coupled["fd_x"])
    pa = need("pyarrow")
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
    need("pandas")
    path = tmp_path / "coupled.csv"
    coupled.to_csv(path)
    verdicts = [
        spinsat.compare(coupled.to_pandas(), reference=REFERENCE),
        spinsat.compare(dict(coupled), reference=REFERENCE),
        spinsat.compare(path, reference=REFERENCE),
        spinsat.compare(spinsat.read_csv(path), reference=str(REFERENCE)),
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
        spinsat.compare(REFERENCE, "unfold-te0.01", bars={"no-such-measure": 1e-6})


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


def test_metrics_are_those_of_spinsat_summary(coupled, cli, tmp_path):
    path = tmp_path / "coupled.csv"
    coupled.to_csv(path)
    code, out, err = cli("summary", path, "--format", "json")
    assert code == 0, err
    assert spinsat.metrics(coupled) == cli_json(out)


def _same_table(df, csv):
    pd = need("pandas")
    want = pd.read_csv(csv, keep_default_na=False, na_values=[""])
    assert list(df.columns) == list(want.columns)
    for name in df.columns:
        got, exp = df[name], want[name]
        if exp.dtype.kind in "fiu":
            np.testing.assert_array_equal(got.to_numpy(float), exp.to_numpy(float), name)
        else:
            assert [("" if x is None else str(x)) for x in got] == \
                [("" if pd.isna(x) else str(x)) for x in exp], name


def test_montecarlo_returns_the_table_of_spinsat_montecarlo(cli, tmp_path):
    pd = need("pandas")
    df = spinsat.montecarlo("unfold-te0.01", runs=4, seed=1)
    assert isinstance(df, pd.DataFrame) and len(df) == 4
    code, _, err = cli("montecarlo", "--case", "unfold-te0.01", "--runs", "4", "--seed", "1",
                       "--out", tmp_path / "mc", "--csv")
    assert code == 0, err
    _same_table(df, tmp_path / "mc" / "runs.csv")
    assert df.attrs["study"]


def test_sweep_returns_the_table_of_spinsat_sweep(cli, tmp_path):
    need("pandas")
    df = spinsat.sweep("unfold-te0.01", {"unfold.damping_per_s": (10.0, 16.0, 3)})
    assert list(df["point"]) == ["0", "1", "2", "nominal"]
    code, _, err = cli("sweep", "--case", "unfold-te0.01", "--param",
                       "unfold.damping_per_s=10.0:16.0:3", "--out", tmp_path / "sw")
    assert code == 0, err
    _same_table(df, tmp_path / "sw" / "sweep.csv")


def test_a_bad_sweep_parameter_is_named():
    with pytest.raises(spinsat.StudyError, match="unfold.nope"):
        spinsat.sweep("unfold-te0.01", ["unfold.nope=1:2:3"])


def _read(path):
    return np.genfromtxt(path, delimiter=",", names=True)


def test_run_gives_the_rows_spinsat_run_writes(coupled, cli, tmp_path):
    out = tmp_path / "cli.csv"
    code, _, err = cli("run", "--case", "unfold-te0.01", "--model", "coupled", "--csv", out)
    assert code == 0, err
    rows = _read(out)
    assert list(rows.dtype.names) == coupled.names
    for name in coupled.names:
        np.testing.assert_array_equal(coupled[name], rows[name], err_msg=name)


def test_run_reproduces_the_analytic_golden(coupled):
    golden = _read(GOLDEN / "analytic" / "unfold-te0.01.coupled.csv")
    idx = np.searchsorted(coupled["t"], golden["t"])
    np.testing.assert_allclose(coupled["t"][idx], golden["t"], rtol=0, atol=1e-12)
    for group in (["sat_wx", "sat_wy", "sat_wz"], ["fd_x", "fd_y", "fd_z"],
                  ["md_x", "md_y", "md_z"], ["alpha1", "alpha2", "alpha3"]):
        scale = max(np.abs(golden[n]).max() for n in group)
        for n in group:
            assert np.abs(coupled[n][idx] - golden[n]).max() <= 1e-9 * scale, n


def test_compare_gives_the_verdict_of_spinsat_compare(coupled, cli, tmp_path):
    path = tmp_path / "coupled.csv"
    coupled.to_csv(path)
    rel = "fixtures/golden/reference/unfold-te0.01.csv"
    code, out, err = cli("compare", path, rel, "--format", "json")
    assert code == 0, err
    assert spinsat.compare(path, "unfold-te0.01").to_dict() == cli_json(out)
    # A bar that fails: the same lines, the same exit-1 verdict, the same FAIL line.
    code, out, err = cli("compare", path, rel, "--format", "json", "--bar", "fd=1e-12")
    v = spinsat.compare(path, "unfold-te0.01", bars={"fd": 1e-12})
    assert code == 1 and v.to_dict() == cli_json(out) and not v.passed
    assert v.failure == err.strip().splitlines()[-1]


def test_the_markdown_report_is_what_spinsat_compare_prints(coupled, cli, tmp_path):
    path = tmp_path / "coupled.csv"
    coupled.to_csv(path)
    code, out, _ = cli("compare", path, REFERENCE)
    assert code == 0
    assert spinsat.compare(path, reference=REFERENCE).report == out


@pytest.mark.parametrize("python, args", [
    (lambda: spinsat.Scenario(set={"unfold.damping_per_s": -1}),
     ["scenario", "show", "--set", "unfold.damping_per_s=-1"]),
    (lambda: spinsat.Scenario(set={"unfold.no_such_field": 1.0}),
     ["scenario", "show", "--set", "unfold.no_such_field=1.0"]),
    (lambda: spinsat.run("no-such-case"),
     ["run", "--case", "no-such-case", "--model", "coupled", "--csv", "/dev/null"]),
    (lambda: spinsat.compare(REFERENCE, "unfold-te0.01", reference=REFERENCE,
                             bars={"no-such-measure": 1e-6}),
     ["compare", REFERENCE, REFERENCE, "--case", "unfold-te0.01", "--bar",
      "no-such-measure=1e-06"]),
    (lambda: spinsat.compare(REFERENCE, "unfold-te0.4", reference=REFERENCE),
     ["compare", REFERENCE, REFERENCE, "--case", "unfold-te0.4"]),
    (lambda: spinsat.sweep("unfold-te0.01", ["unfold.nope=1:2:3"]),
     ["sweep", "--case", "unfold-te0.01", "--param", "unfold.nope=1:2:3"]),
])
def test_errors_carry_the_command_lines_message(python, args, cli):
    code, _, err = cli(*args)
    assert code == 2
    with pytest.raises(spinsat.SpinsatError) as e:
        python()
    assert str(e.value) == cli_error(err)


def test_a_file_missing_a_column_is_refused_as_spinsat_compare_refuses_it(coupled, cli,
                                                                           tmp_path):
    cols = dict(coupled)
    del cols["md_z"]
    path = tmp_path / "no-md_z.csv"
    spinsat.Trajectory(cols).to_csv(path)
    code, _, err = cli("compare", path, REFERENCE)
    assert code == 2
    with pytest.raises(spinsat.TrajectoryError) as e:
        spinsat.compare(path, reference=REFERENCE)
    assert str(e.value) == cli_error(err)
    assert "md_z" in str(e.value)


def test_the_golden_is_the_committed_file():
    g = spinsat.golden("unfold-te0.01")
    rows = _read(REFERENCE)
    for name in g:
        np.testing.assert_array_equal(g[name], rows[name], err_msg=name)
    assert set(spinsat.GOLDEN_CASES) >= {"unfold-te0.01", "expand-te0.01"}


def _snapshot(case: str) -> dict[str, dict[str, str]]:
    """The gate's committed audit snapshot of `case` (tests/snapshots, three figures)."""
    text = (GOLDEN.parents[1] / "tests" / "snapshots" / f"gate__audit__audit-{case}.snap")
    out, model = {}, None
    for line in text.read_text().split("---")[2].splitlines():
        if line and not line.startswith(" "):
            model = line.rstrip(":")
            out[model] = {}
        elif line.strip():
            k, v = line.strip().split(": ", 1)
            out[model][k] = v.strip('"')
    return out


def test_the_audit_gives_the_gates_snapshot(coupled):
    snap = _snapshot("unfold-te0.01")
    for model, traj in [("coupled", coupled), ("paper", spinsat.run("unfold-te0.01", "paper"))]:
        a = spinsat.audit(traj, "unfold-te0.01")
        want = snap[model]
        assert f"{a.values['e0_j']:.3e}".replace("e+0", "e") == want["E0_J"]
        assert f"{a.values['h0_norm_n_m_s']:.3e}".replace("e+0", "e") == want["H0_N_m_s"]
        drift = a.values["angular_momentum_drift_rel"]
        if want["angular_momentum_drift_rel"].startswith("<1e-12"):
            assert drift < 1e-12
        else:
            assert f"{drift:.2e}".replace("e-0", "e-") == want["angular_momentum_drift_rel"]
    # The paper's equations do not conserve H (docs/physics.md §3): the audit fails them.
    assert not spinsat.audit(spinsat.run("unfold-te0.01", "paper"), "unfold-te0.01").passed


def test_a_run_releases_the_gil():
    """While a run integrates (model E, about half a second), Python code on another thread
    goes on: with the GIL held it could not run at all until the call returned."""
    import threading

    done, ticks = threading.Event(), []

    def work():
        spinsat.run("expand-te0.01", "coupled")
        done.set()

    worker = threading.Thread(target=work)
    worker.start()
    start = time.perf_counter()
    while not done.is_set():
        ticks.append(time.perf_counter() - start)
        time.sleep(0.001)
    worker.join()
    # Ticks all through the run, not a burst after it: one in its first tenth.
    assert len(ticks) > 50 and ticks[-1] > 0.1
    assert sum(1 for t in ticks if t < ticks[-1] / 10) > 5
