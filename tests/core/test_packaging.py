"""A plain (wheel) install finds the model package, the analyses and the benchmarks."""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from workbench.core.paths import resource_dir

REPO = Path(__file__).resolve().parents[2]

CHECK = """
import json, workbench, workbench.core.paths as p
from workbench.core.analyses import discover
from workbench.core.bench import load_cases
from workbench.core.provenance import git_state
print(json.dumps({"package": workbench.__file__, "urdf": str(p.model_dir()), "git": git_state(),
                  "analyses": list(discover()), "cases": [c.name for c in load_cases(True)]}))
"""


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(out),
            str(REPO),
        ],
        check=True,
        capture_output=True,
        text=True,
        timeout=300,
    )
    (path,) = out.glob("workbench-*.whl")
    return path


def test_wheel_carries_resources(wheel: Path) -> None:
    names = set(zipfile.ZipFile(wheel).namelist())
    assert "workbench/_data/urdf/package.xml" in names
    assert "workbench/_data/analyses/frog/grasp_force_bounds.py" in names
    assert "workbench/_data/benchmarks/bench_frog_grasp_force.py" in names
    assert "workbench/core/cli.py" in names
    entry_points = next(n for n in names if n.endswith("entry_points.txt"))
    assert (
        "workbench = workbench.core.cli:main" in zipfile.ZipFile(wheel).read(entry_points).decode()
    )


def test_wheel_install_finds_resources(wheel: Path, tmp_path: Path) -> None:
    target = tmp_path / "site"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "--no-deps",
            "-q",
            "--target",
            str(target),
            str(wheel),
        ],
        check=True,
        capture_output=True,
        text=True,
        timeout=300,
    )
    env = {**os.environ, "PYTHONPATH": str(target)}
    proc = subprocess.run(
        [sys.executable, "-c", CHECK],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )
    import json

    found = json.loads(proc.stdout)
    assert found["package"].startswith(str(target))  # the wheel, not the checkout
    assert found["urdf"] == str(target / "workbench" / "_data" / "urdf")
    assert "frog-grasp-force-bounds" in found["analyses"]
    assert "frog-global" in found["cases"]
    # provenance of a wheel install: the commit the wheel was built from
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=REPO, capture_output=True, text=True)
    assert found["git"]["commit"] == head.stdout.strip()
    assert found["git"]["dirty"] in (True, False)


def test_checkout_resources_and_bad_name() -> None:
    assert resource_dir("urdf") == REPO / "urdf"
    assert (resource_dir("urdf") / "package.xml").is_file()
    with pytest.raises(ValueError, match="unknown resource 'meshes'"):
        resource_dir("meshes")
