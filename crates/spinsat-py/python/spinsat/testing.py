"""spinsat in your pytest suite: hold your model's trajectory to the reference.

::

    from spinsat.testing import assert_agrees

    def test_my_model_agrees_with_the_reference():
        df = my_model.simulate("unfold-te0.01")        # columns of docs/format.md
        assert_agrees(df, "unfold-te0.01")

On failure the AssertionError carries the verdict table (every measure with its value,
its bar and pass or FAIL) and names the measures over their bars; pytest prints it.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from . import Verdict, compare


def assert_agrees(trajectory: Any, case: str | None = None, reference: Any = None,
                  bars: Mapping[str, float] | list[str] | None = None, *,
                  tolerance: float | None = None, scenario: Any = None,
                  label: str | None = None) -> Verdict:
    """Assert that ``trajectory`` passes the verdict of ``spinsat compare`` against
    ``reference`` (default: the case's reference golden) at ``bars`` (default: the case
    model's bars). Returns the verdict; raises AssertionError with the verdict table."""
    v = compare(trajectory, case=case, reference=reference, bars=bars, tolerance=tolerance,
                scenario=scenario, label=label)
    if not v.passed:
        raise AssertionError(
            f"{v.subject} does not agree with {v.reference} (case `{v.case}`)\n"
            f"{v.failure}\n\n{v.markdown}")
    return v
