"""The registry of analyses: one script per paper figure/table in ``analyses/``.

Each script is a thin module that defines

* ``NAME``: the CLI name, kebab-case (``frog-grasp-force-bounds``);
* ``TITLE``: a short title for the report;
* ``REPRODUCES``: the paper result it reproduces (``"004 §II-E eqs. 1-6, §III-A"``);
* ``DESCRIPTION``: one line for ``workbench list``;
* ``ORDER``: an integer that sorts the report (optional, default 100);
* ``run(run: workbench.core.runs.Run) -> None``: calls the workbench and writes its outputs;

and ends with ``if __name__ == "__main__": raise SystemExit(main(NAME))`` so it can also be
run directly as ``python analyses/<script>.py [--quick] ...``.
"""

from __future__ import annotations

import re
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from workbench.core.names import unknown_name_message
from workbench.core.paths import load_module, resource_dir

if TYPE_CHECKING:
    from workbench.core.runs import Run

_NAME_PATTERN = re.compile(r"^[a-z0-9]+(-[a-z0-9]+)*$")
_REQUIRED = ("NAME", "TITLE", "REPRODUCES", "DESCRIPTION", "run")


@dataclass(frozen=True)
class Analysis:
    """One registered analysis script."""

    name: str
    title: str
    reproduces: str
    description: str
    order: int
    path: Path
    run: Callable[[Run], None]


def _load(path: Path, root: Path) -> Analysis:
    folder = path.parent.relative_to(root).parts  # () or (device,)
    module = load_module(path, ".".join(("workbench_analyses", *folder)))
    missing = [attr for attr in _REQUIRED if not hasattr(module, attr)]
    if missing:
        raise ImportError(f"analysis {path} does not define {', '.join(missing)}.")
    if not _NAME_PATTERN.match(module.NAME):
        raise ImportError(f"analysis {path}: NAME = {module.NAME!r} must be kebab-case.")
    return Analysis(
        name=module.NAME,
        title=module.TITLE,
        reproduces=module.REPRODUCES,
        description=module.DESCRIPTION,
        order=int(getattr(module, "ORDER", 100)),
        path=path,
        run=module.run,
    )


def discover(root: Path | None = None) -> dict[str, Analysis]:
    """All analyses in ``root`` (default: the installed ``analyses/``), in report order.

    Scripts live in one folder per device (``analyses/<device>/<script>.py``); scripts directly
    in ``root`` are found too. Files and folders starting with ``_`` are skipped.
    """
    root = resource_dir("analyses") if root is None else Path(root)
    found: dict[str, Analysis] = {}
    scripts = sorted([*root.glob("*.py"), *root.glob("*/*.py")])
    for path in scripts:
        if any(part.startswith("_") for part in path.relative_to(root).parts):
            continue
        analysis = _load(path, root)
        if analysis.name in found:
            raise ImportError(
                f"analysis name {analysis.name!r} is defined by both {found[analysis.name].path} "
                f"and {path}."
            )
        found[analysis.name] = analysis
    return dict(sorted(found.items(), key=lambda item: (item[1].order, item[0])))


def get(name: str, root: Path | None = None) -> Analysis:
    """The analysis called ``name``.

    Raises:
        ValueError: for an unknown name, listing close matches.
    """
    analyses = discover(root)
    if name not in analyses:
        raise ValueError(unknown_name_message("analysis", name, list(analyses)))
    return analyses[name]


def main(name: str, argv: list[str] | None = None) -> int:
    """Entry point of an analysis script run directly: ``workbench run NAME`` with its flags."""
    from workbench.core.cli import main as cli_main

    args = sys.argv[1:] if argv is None else argv
    return cli_main(["run", name, *args])
