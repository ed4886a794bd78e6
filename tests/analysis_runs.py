"""Shared helpers of the analysis tests: one quick `workbench reproduce` session per module."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import pytest

from workbench.core.cli import main


def reproduce_quick(tmp_path_factory: pytest.TempPathFactory, names: Sequence[str]) -> Path:
    """Run ``workbench reproduce --quick --only names`` into a temporary folder; its session."""
    out = tmp_path_factory.mktemp("runs")
    argv = ["reproduce", "--quick", "--only", *names, "--out", str(out), "--no-progress"]
    assert main(argv) == 0
    (session,) = (out / "reproduce").iterdir()
    return session


def run_summary(session: Path, name: str) -> tuple[Path, dict]:
    """(run folder, summary.json) of analysis ``name`` in a reproduce session."""
    (run_dir,) = (session / name).iterdir()
    return run_dir, json.loads((run_dir / "summary.json").read_text())
