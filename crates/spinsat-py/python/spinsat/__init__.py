"""spinsat from Python: the scenario, the models, the verdict and the studies.

spinsat is a verification harness for the dynamics of a spinning satellite deploying
inflatable protective structures: exact Newton–Euler models, an independent rapier
reference, and the verdict of `spinsat compare`, which judges any trajectory — yours —
against the reference. Everything the command line does, as Python users expect::

    import spinsat
    s = spinsat.Scenario()                                   # the embedded fixture
    traj = spinsat.run("unfold-te0.01", model="coupled")     # columns of NumPy arrays
    df = traj.to_pandas()                                    # pandas, without a copy
    v = spinsat.compare(df)                                  # against the reference golden
    print(v.passed, v.markdown)

Trajectories are the CSV format of docs/format.md as columns (``t``, ``sat_rx`` …
``sat_wz``, ``ips<k>_*``, ``alpha<k>``, ``alpha<k>_dot``, ``fd_x`` … ``md_z``,
``e_spring``); any function taking a trajectory takes a :class:`Trajectory`, a pandas
DataFrame, a pyarrow Table, a dict of arrays or a CSV path. Errors are
:class:`SpinsatError` subclasses carrying the command line's messages.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import numpy as np

from . import _spinsat
from ._spinsat import (
    GOLDEN_CASES,
    PAPER_FIXTURE_NAME,
    Audit,
    CompareError,
    Line,
    Outcome,
    Scenario,
    ScenarioError,
    SimulationError,
    SpinsatError,
    StudyError,
    TrajectoryError,
    Verdict,
)

__all__ = [
    "GOLDEN_CASES",
    "PAPER_FIXTURE_NAME",
    "Audit",
    "CompareError",
    "Line",
    "Outcome",
    "Scenario",
    "ScenarioError",
    "SimulationError",
    "SpinsatError",
    "StudyError",
    "Trajectory",
    "TrajectoryError",
    "Verdict",
    "audit",
    "compare",
    "golden",
    "metrics",
    "montecarlo",
    "read_csv",
    "run",
    "sweep",
]

MODELS = ("coupled", "paper", "free-flight", "reference")


class Trajectory(Mapping[str, np.ndarray]):
    """A trajectory as columns: one 1-D float64 NumPy array per CSV column.

    A read-only mapping ``name -> array`` in the CSV's column order, plus the case and
    the model that made it and the run's statistics (``info``). ``to_pandas()`` and
    ``to_arrow()`` wrap the same buffers (no copy); ``to_csv(path)`` writes the format
    of docs/format.md.
    """

    def __init__(self, columns: Mapping[str, np.ndarray], case: str | None = None,
                 model: str | None = None, info: Mapping[str, Any] | None = None):
        self._columns = dict(columns)
        self.case = case
        self.model = model
        self.info = dict(info or {})

    def __getitem__(self, name: str) -> np.ndarray:
        return self._columns[name]

    def __iter__(self):
        return iter(self._columns)

    def __len__(self) -> int:
        return len(self._columns)

    @property
    def rows(self) -> int:
        """The number of rows."""
        return len(self._columns["t"]) if "t" in self._columns else 0

    @property
    def names(self) -> list[str]:
        """The column names, in CSV order."""
        return list(self._columns)

    def to_pandas(self):
        """The columns as a pandas DataFrame sharing the arrays' memory."""
        import pandas as pd

        return pd.DataFrame(self._columns, copy=False)

    def to_arrow(self):
        """The columns as a pyarrow Table (float64 columns wrap the arrays, no copy)."""
        import pyarrow as pa

        return pa.table(self._columns)

    def to_csv(self, path: str | os.PathLike) -> None:
        """Write the trajectory CSV (docs/format.md), shortest round-trip decimals."""
        names = self.names
        cols = [self._columns[n] for n in names]
        with open(path, "w", encoding="utf-8") as f:
            f.write(",".join(names) + "\n")
            f.writelines(",".join(repr(float(x)) for x in row) + "\n" for row in zip(*cols))

    def __repr__(self) -> str:
        return (f"Trajectory(case={self.case!r}, model={self.model!r}, "
                f"{self.rows} rows × {len(self)} columns)")


def _scenario(scenario: Scenario | str | os.PathLike | None,
              set: Mapping[str, Any] | None = None) -> Scenario | None:
    if isinstance(scenario, Scenario):
        if set:
            raise TypeError("give either a Scenario or set=, not both (Scenario(..., set=...))")
        return scenario
    if scenario is None and not set:
        return None
    return Scenario(scenario, set=set)


def run(case: str, model: str = "coupled", *, scenario: Scenario | str | None = None,
        set: Mapping[str, Any] | None = None, rtol: float = 1e-12,
        rk4_step_s: float | None = None, max_steps: int = 100_000_000,
        timeout_s: float = 600.0, ref_dt_s: float | None = None,
        method: str | None = None) -> Trajectory:
    """Simulate ``case`` with ``model`` (``coupled``, ``paper``, ``free-flight`` or
    ``reference``) as ``spinsat run`` does, and return its trajectory as columns.

    ``scenario`` is a :class:`Scenario` or a fixture path (default: the embedded fixture),
    ``set`` its overrides ``{path: value}``. ``method`` (``dopri5`` or ``radau5``; default
    the case's, as ``spinsat run --method``), ``rtol`` (atol = rtol/10) or ``rk4_step_s``
    set the analytic models' integrator, ``ref_dt_s`` the reference's finer step. The run
    releases the GIL. Raises :class:`SimulationError` naming the time and the body when a
    run does not finish.
    """
    cols, info = _spinsat.run_columns(case, model, _scenario(scenario, set), rtol,
                                      rk4_step_s, max_steps, timeout_s, ref_dt_s, method)
    return Trajectory(cols, case=case, model=model, info=info)


def read_csv(path: str | os.PathLike) -> Trajectory:
    """Read a trajectory CSV (the optional column groups may be absent), with the checks
    and messages of ``spinsat compare``."""
    return Trajectory(_spinsat.read_csv_columns(os.fspath(path)),
                      model=os.path.basename(os.fspath(path)))


def golden(case: str) -> Trajectory:
    """The reference golden of ``case`` (fixtures/golden/reference/<case>.csv of the
    embedded fixture, built into the package): what :func:`compare` judges against by
    default. ``GOLDEN_CASES`` names the cases that have one."""
    return Trajectory(_spinsat.golden_columns(case), case=case, model="reference golden")


_TRAJECTORY_PREFIXES = ("t", "sat_", "ips", "alpha", "fd_", "md_", "e_spring")


def _input(traj: Any, label: str | None = None):
    """What the extension takes: a path, or (label, {name: contiguous float64 array})."""
    if isinstance(traj, (str, os.PathLike)):
        return os.fspath(traj)
    if isinstance(traj, Trajectory):
        label = label or (f"{traj.model} run" if traj.model else "Trajectory")
        items = traj.items()
    elif hasattr(traj, "to_pydict") and hasattr(traj, "column_names"):  # pyarrow.Table
        label = label or "Table"
        items = ((n, traj.column(n).to_numpy()) for n in traj.column_names)
    elif hasattr(traj, "columns") and hasattr(traj, "to_numpy"):  # pandas.DataFrame
        label = label or "DataFrame"
        items = ((str(n), traj[n].to_numpy()) for n in traj.columns)
    elif isinstance(traj, Mapping):
        label = label or "dict"
        items = traj.items()
    else:
        raise TypeError(
            "a trajectory is a spinsat.Trajectory, a pandas DataFrame, a pyarrow Table, "
            f"a dict of arrays or a CSV path, not {type(traj).__name__}")
    cols = {}
    for name, col in items:
        try:
            cols[str(name)] = np.ascontiguousarray(col, dtype=np.float64).reshape(-1)
        except (TypeError, ValueError) as e:
            if str(name).startswith(_TRAJECTORY_PREFIXES):
                raise TrajectoryError(f"{label}: column `{name}` is not numbers ({e})") from None
            # Extra columns that are not numbers are ignored, as in a CSV file.
    return (label, cols)


def compare(trajectory: Any, case: str | None = None, reference: Any = None,
            bars: Mapping[str, float] | list[str] | None = None, *,
            tolerance: float | None = None, scenario: Scenario | str | None = None,
            set: Mapping[str, Any] | None = None, label: str | None = None) -> Verdict:
    """Judge ``trajectory`` against ``reference`` exactly as ``spinsat compare`` does.

    ``reference`` defaults to the reference golden of the case
    (fixtures/golden/reference/<case>.csv, for the embedded fixture without overrides).
    ``case`` defaults to the one case both fit; ``bars`` changes single bars
    (``{"fd": 1e-5}`` or ``["fd=1e-5"]``, as ``--bar``), ``tolerance`` every NRMSE bar
    (as ``--tolerance``). Returns the :class:`Verdict`; raises :class:`CompareError` when
    a file is not a trajectory of the case (naming the file and what does not fit).
    """
    ref = None if reference is None else _input(reference, "reference")
    return _spinsat.compare(_input(trajectory, label), ref, case, bars, tolerance,
                            _scenario(scenario, set))


def audit(trajectory: Any, case: str | None = None, *, tolerances: str = "analytic",
          scenario: Scenario | str | None = None,
          set: Mapping[str, Any] | None = None) -> Audit:
    """The conservation audit of ``trajectory`` (every column of the format): P, H, E and
    |q| recomputed from its body states and the scenario's mass properties, held to the
    ``analytic`` models' tolerances or the ``reference``'s."""
    return _spinsat.audit(_input(trajectory), case, tolerances, _scenario(scenario, set))


def metrics(trajectory: Any, case: str | None = None, *,
            scenario: Scenario | str | None = None) -> dict[str, float | None]:
    """The per-run metrics of a trajectory, as ``spinsat summary`` prints them."""
    return _spinsat.metrics_columns(_input(trajectory), case, _scenario(scenario))


def _frame(cols: Mapping[str, Any]):
    try:
        import pandas as pd
    except ImportError:
        return dict(cols)
    return pd.DataFrame(dict(cols), copy=False)


def montecarlo(case: str, runs: int, seed: int = 1, model: str = "coupled", *,
               scenario: Scenario | str | None = None, set: Mapping[str, Any] | None = None,
               rtol: float | None = None, timeout_s: float = 600.0,
               max_hours: float = 1.0):
    """A Monte Carlo study of ``case`` (``spinsat montecarlo``): ``runs`` runs drawing the
    fixture's ``[[dispersion]]`` set, run i's draws depending only on (seed, i), in
    parallel without the GIL. Returns the table of ``runs.parquet`` as a pandas DataFrame
    (a dict of arrays without pandas): run, seed, the values applied, the metrics, status,
    error. ``df.attrs["study"]`` holds the study's description. A study whose estimated
    wall time exceeds ``max_hours`` is refused before it starts, as on the command line."""
    cols, info = _spinsat.montecarlo_columns(case, runs, seed, model,
                                             _scenario(scenario, set), rtol, timeout_s,
                                             max_hours)
    df = _frame(cols)
    if hasattr(df, "attrs"):
        import json

        df.attrs["study"] = json.loads(info) if info else {}
    return df


def sweep(case: str, params: Mapping[str, tuple[float, float, int]] | list[str],
          model: str = "coupled", *, scenario: Scenario | str | None = None,
          set: Mapping[str, Any] | None = None, rtol: float | None = None,
          timeout_s: float = 600.0, max_hours: float = 1.0):
    """Sweep ``case`` over one or two fixture fields (``spinsat sweep``): ``params`` as
    ``{"case[unfold-te0.01].interval_s": (0, 0.5, 51)}`` or ``["PATH=FROM:TO:N"]``. Every
    point is validated before any runs. Returns the table of ``sweep.csv`` as a DataFrame
    (point, the axes, the metrics, status, error; the nominal fixture last)."""
    if isinstance(params, Mapping):
        texts = []
        for path, spec in params.items():
            lo, hi, n = spec
            texts.append(f"{path}={lo!r}:{hi!r}:{int(n)}")
    else:
        texts = list(params)
    return _frame(_spinsat.sweep_columns(case, texts, model, _scenario(scenario, set), rtol,
                                         timeout_s, max_hours))
