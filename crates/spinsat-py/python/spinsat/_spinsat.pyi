"""Type stubs of the extension module spinsat._spinsat (crates/spinsat-py/src)."""

import os
from collections.abc import Mapping, Sequence
from typing import Any, TypeAlias

import numpy as np
import numpy.typing as npt

PAPER_FIXTURE_NAME: str
PAPER_FIXTURE_TOML: str
GOLDEN_CASES: list[str]

class SpinsatError(Exception):
    """Base of every spinsat error; the message is the one `spinsat` prints."""

class ScenarioError(SpinsatError):
    """A fixture, an override or a case that does not validate (file, field path, value)."""

class TrajectoryError(SpinsatError):
    """A trajectory that cannot be read (source, column, row)."""

class SimulationError(SpinsatError):
    """A model run that did not finish (time, body)."""

class CompareError(SpinsatError):
    """A trajectory not of the case, a bad bar, no reference (file, measure)."""

class StudyError(SpinsatError):
    """A sweep or Monte Carlo study that cannot start (parameter, field)."""

class Scenario:
    """A validated scenario: the embedded fixture or a TOML file, with overrides."""

    def __init__(self, fixture: str | os.PathLike[str] | None = None, *,
                 set: Mapping[str, Any] | Sequence[str] | None = None) -> None: ...
    @property
    def source(self) -> str: ...
    @property
    def toml(self) -> str: ...
    @property
    def overrides(self) -> list[str]: ...
    @property
    def warnings(self) -> list[str]: ...
    @property
    def cases(self) -> list[str]: ...
    @property
    def flights(self) -> list[str]: ...
    def case(self, name: str) -> dict[str, Any]: ...
    def params(self) -> dict[str, dict[str, Any]]: ...
    def mass_properties(self) -> dict[str, Any]: ...

class Line:
    """One line of the verdict table."""

    key: str
    label: str
    unit: str
    value: float | None
    bar: float | None
    verdict: str
    detail: str
    passed: bool

class Outcome:
    """What a verdict and an audit share: pass or FAIL and the table as markdown."""

    passed: bool
    markdown: str
    def __bool__(self) -> bool: ...

class Verdict(Outcome):
    """The verdict of `spinsat compare`."""

    case: str
    model: str
    subject: str
    reference: str
    grid: str
    lines: list[Line]
    not_checked: list[str]
    report: str
    json: str
    failure: str
    def to_dict(self) -> dict[str, Any]: ...
    def failures(self) -> list[Line]: ...
    def line(self, key: str) -> Line: ...

class Audit(Outcome):
    """The conservation audit of a trajectory."""

    case: str
    values: dict[str, float]
    checks: list[tuple[str, float, float, bool]]
    def to_dict(self) -> dict[str, Any]: ...

_Input: TypeAlias = str | tuple[str, dict[str, npt.NDArray[np.float64]]]

def run_columns(case: str, model: str, scenario: Scenario | None = None, rtol: float = ...,
                rk4_step_s: float | None = None, max_steps: int = ..., timeout_s: float = ...,
                ref_dt_s: float | None = None, method: str | None = None
                ) -> tuple[dict[str, npt.NDArray[np.float64]], dict[str, Any]]: ...
def read_csv_columns(path: str | os.PathLike[str]) -> dict[str, npt.NDArray[np.float64]]: ...
def golden_columns(case: str) -> dict[str, npt.NDArray[np.float64]]: ...
def compare(trajectory: _Input, reference: _Input | None = None, case: str | None = None,
            bars: Mapping[str, float] | Sequence[str] | None = None,
            tolerance: float | None = None, scenario: Scenario | None = None) -> Verdict: ...
def audit(trajectory: _Input, case: str | None = None, tolerances: str = "analytic",
          scenario: Scenario | None = None) -> Audit: ...
def montecarlo_columns(case: str, runs: int, seed: int = 1, model: str = "coupled",
                       scenario: Scenario | None = None, rtol: float | None = None,
                       timeout_s: float = ..., max_hours: float = ...
                       ) -> tuple[dict[str, Any], str]: ...
def sweep_columns(case: str, params: Sequence[str], model: str = "coupled",
                  scenario: Scenario | None = None, rtol: float | None = None,
                  timeout_s: float = ..., max_hours: float = ...) -> dict[str, Any]: ...
def metrics_columns(trajectory: _Input, case: str | None = None,
                    scenario: Scenario | None = None) -> dict[str, float | None]: ...
