"""What the tests share: the repository, its goldens, and the command line built from it
(the oracle of the API tests: the same run, verdict and message from `spinsat`)."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
GOLDEN = ROOT / "fixtures" / "golden"


@pytest.fixture(scope="session")
def cli():
    """Run `spinsat ARGS…` from the repository root: (exit status, stdout, stderr).

    The binary is the one `cargo build --release` leaves in target/ (CI builds it before
    this step); it is built here when missing."""
    exe = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "release" / "spinsat"
    if not exe.exists():
        subprocess.run(["cargo", "build", "--release", "--bin", "spinsat"], cwd=ROOT,
                       check=True)

    def run(*args: str):
        p = subprocess.run([str(exe), *map(str, args)], cwd=ROOT, capture_output=True,
                           text=True, check=False)
        return p.returncode, p.stdout, p.stderr

    return run


def need(module: str):
    """Import `module`, or skip the test without it — unless SPINSAT_PY_REQUIRE (a comma
    list, as .ci/python-test sets it) names it: there a missing module fails."""
    required = os.environ.get("SPINSAT_PY_REQUIRE", "").split(",")
    if module in required:
        return __import__(module)
    return pytest.importorskip(module)


def cli_error(stderr: str) -> str:
    """The message of the command line's `error: …` line."""
    lines = [l for l in stderr.splitlines() if l.startswith("error: ")]
    assert lines, stderr
    return lines[-1].removeprefix("error: ")


def cli_json(stdout: str) -> dict:
    return json.loads(stdout)
