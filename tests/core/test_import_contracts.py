"""The import contracts of pyproject.toml (DESIGN.md, "Layout") hold, and a planted violation of
each one breaks ``lint-imports`` (the check .ci/run runs before the tests)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def _lint_imports() -> str:
    """The ``lint-imports`` script of this interpreter's environment."""
    beside = Path(sys.executable).parent / "lint-imports"
    found = str(beside) if beside.is_file() else shutil.which("lint-imports")
    if found is None:
        pytest.skip("lint-imports is not installed: pip install -e '.[test]'")
    return found


def _lint(root: Path) -> subprocess.CompletedProcess:
    """``lint-imports`` on the ``workbench`` package under ``root`` with the repo's contracts."""
    env = {**os.environ, "PYTHONPATH": str(root)}
    return subprocess.run(
        [_lint_imports(), "--config", str(root / "pyproject.toml"), "--no-cache"],
        cwd=root,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )


@pytest.fixture(scope="module")
def lint_available() -> None:
    pytest.importorskip("importlinter", reason="install the test extra: pip install -e '.[test]'")


def _copy_package(tmp_path: Path) -> Path:
    shutil.copytree(
        REPO / "workbench",
        tmp_path / "workbench",
        ignore=shutil.ignore_patterns("__pycache__", "_data"),
    )
    shutil.copy(REPO / "pyproject.toml", tmp_path / "pyproject.toml")
    return tmp_path


def test_the_tree_keeps_every_contract(lint_available: None) -> None:
    result = _lint(REPO)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "0 broken" in result.stdout


@pytest.mark.parametrize(
    ("module", "planted", "contract"),
    [
        ("core/summary.py", "import workbench.devices.frog.params.gripper", "core imports no"),
        ("core/report.py", "import workbench.physics.objects", "core imports no"),
        ("physics/min_jerk.py", "import workbench.devices.softdelta.kinematics", "physics imports"),
        (
            "devices/frog/grasp_force.py",
            "import workbench.devices.bcl13.params.hand",
            "devices do not import each other",
        ),
        (
            "devices/softdelta/kinematics.py",
            "import workbench.devices.softhandler.params.cell",
            "devices do not import each other",
        ),
        (
            "devices/frog/params/gripper.py",
            "import workbench.devices.frog.rigs.closing",
            "inside a device",
        ),
        (
            "devices/ffa_hand/systems/taxel_array.py",
            "import workbench.devices.ffa_hand.diagram",
            "inside a device",
        ),
    ],
)
def test_a_planted_violation_breaks_its_contract(
    tmp_path: Path, lint_available: None, module: str, planted: str, contract: str
) -> None:
    root = _copy_package(tmp_path)
    target = root / "workbench" / module
    target.write_text(target.read_text() + f"\n{planted}  # planted violation\n")
    result = _lint(root)
    assert result.returncode != 0, result.stdout
    broken = [line for line in result.stdout.splitlines() if " BROKEN" in line]
    assert any(contract in line for line in broken), result.stdout
