"""Provenance of a run: code version, environment, parameters, seed, wall time, host."""

from __future__ import annotations

import hashlib
import importlib.metadata
import json
import os
import platform
import socket
import subprocess
import sys
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from workbench.core.paths import model_dir, repo_root

#: Distributions whose versions every provenance record lists (when installed).
TRACKED_PACKAGES = (
    "workbench",
    "drake",
    "numpy",
    "scipy",
    "pandas",
    "matplotlib",
    "proxsuite",
    "scikit-learn",
    "tqdm",
    "torch",
    "dask",
    "distributed",
)


def git_state() -> dict[str, Any]:
    """{"commit": sha or None, "dirty": bool or None} of the checkout the code runs from."""
    root = repo_root()
    if root is None:
        build_info = Path(__file__).resolve().parents[1] / "_data" / "build_info.json"
        if build_info.is_file():
            return json.loads(build_info.read_text())
        return {"commit": None, "dirty": None, "note": "installed without a build record"}

    def git(*args: str) -> str:
        return subprocess.run(
            ["git", *args], cwd=root, capture_output=True, text=True, check=True, timeout=10
        ).stdout.strip()

    try:
        commit = git("rev-parse", "HEAD")
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "dirty": None, "note": "git unavailable or no commit yet"}
    try:
        dirty = bool(git("status", "--porcelain", "--untracked-files=no"))
    except (OSError, subprocess.SubprocessError):
        dirty = None
    return {"commit": commit, "dirty": dirty}


def code_fingerprint() -> str:
    """sha256 (16 hex digits) of the workbench's Python sources and model files.

    Sweep stores are keyed by it, so a changed model or rig never reuses stale trials.
    """
    package = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    files = sorted(package.rglob("*.py")) + sorted(p for p in model_dir().rglob("*") if p.is_file())
    for path in files:
        if "__pycache__" in path.parts:
            continue
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def package_versions() -> dict[str, str]:
    """Installed versions of :data:`TRACKED_PACKAGES` ("absent" when not installed)."""
    versions = {}
    for name in TRACKED_PACKAGES:
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = "absent"
    return versions


def now_utc() -> str:
    """The current time, ISO 8601 in UTC."""
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def collect(**fields: Any) -> dict[str, Any]:
    """A provenance record: git state, versions, host, Python, plus the caller's ``fields``."""
    return {
        "git": git_state(),
        "packages": package_versions(),
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "host": socket.gethostname(),
        "cpu_count": os.cpu_count(),
        "command": sys.argv,
        **fields,
    }
