"""Wheel build hook: record the git commit and dirty flag the wheel was built from.

A wheel install has no checkout to ask at run time, so provenance reads
``workbench/_data/build_info.json`` written here.
"""

from __future__ import annotations

import json
import subprocess
import tempfile
from pathlib import Path
from typing import Any

from hatchling.builders.hooks.plugin.interface import BuildHookInterface


def _git(root: str, *args: str) -> str | None:
    try:
        return subprocess.run(
            ["git", *args], cwd=root, capture_output=True, text=True, check=True, timeout=10
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None


class CustomBuildHook(BuildHookInterface):
    def initialize(self, version: str, build_data: dict[str, Any]) -> None:
        if self.target_name != "wheel" or version == "editable":
            return  # an editable install runs from the checkout and asks git directly
        status = _git(self.root, "status", "--porcelain", "--untracked-files=no")
        info = {
            "commit": _git(self.root, "rev-parse", "HEAD"),
            "dirty": None if status is None else bool(status),
            "source": "recorded when the wheel was built",
        }
        path = Path(tempfile.mkdtemp()) / "build_info.json"
        path.write_text(json.dumps(info) + "\n")
        build_data["force_include"][str(path)] = "workbench/_data/build_info.json"
