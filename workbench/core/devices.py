"""The registry of devices: one folder per device, found by discovery, never by a list.

A device is a package whose ``__init__.py`` defines ``DEVICE = Device(...)``: its name, title,
paper, params class, build function and scene. Built-in devices live in
``workbench/devices/<name>/``; folders on ``WORKBENCH_DEVICE_PATH`` (``os.pathsep``-separated,
each holding device packages) are searched too, so a user's gripper (or the toy device of the
tests) is registered by adding its folder and nothing else. Discovery imports each device's
``__init__`` only, which must stay light (params, no Drake diagram): the build function imports
the device's diagram when called.
"""

from __future__ import annotations

import importlib
import importlib.util
import os
import pkgutil
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

from workbench.core.names import unknown_name_message

__all__ = ["DEVICE_PATH_VARIABLE", "BuiltDevice", "Device", "discover_devices", "get_device"]

#: Environment variable listing extra folders of device packages.
DEVICE_PATH_VARIABLE = "WORKBENCH_DEVICE_PATH"
_BUILTIN_PACKAGE = "workbench.devices"
_USER_NAMESPACE = "workbench_user_devices"


@dataclass(frozen=True)
class BuiltDevice:
    """A device's default diagram, closed so it can be simulated as it is.

    Attributes:
        diagram: the built Diagram (every input port connected, or fixed by ``prepare``).
        plant: its MultibodyPlant.
        prepare: called with the root context before simulating: fixes any free input port
            and sets the initial state; None when nothing is needed.
        handles: the device's own handles (e.g. ``FrogDiagram``), for callers that want more.
    """

    diagram: Any
    plant: Any
    prepare: Callable[[Any], None] | None = None
    handles: Any = None


@dataclass(frozen=True)
class Device:
    """One registered device.

    Attributes:
        name: the folder name, snake_case (``frog``); the CLI also accepts ``-`` for ``_``.
        title: a short human title (``FROG, cable-driven 5-finger gripper``).
        paper: the seed paper it reproduces (``004``), or "" for a device of one's own.
        params: the device config dataclass; ``params()`` is the default device.
        build: ``build(params=None, *, meshcat=None) -> BuiltDevice``; Meshcat is optional.
        scene: the ``scene.dmd.yaml`` to view live: a ``package://`` URL of the model package
            or a path (absolute, or relative to the device folder); None if it has none.
        record_pipeline: for devices driven by an input pipeline (BCL-13's hand tracking):
            ``f(meshcat, *, duration, recording) -> None`` records the pipeline playing;
            None records the scene passively.
        folder: the device's package folder (set by discovery).
    """

    name: str
    title: str
    paper: str
    params: type
    build: Callable[..., BuiltDevice]
    scene: str | None = None
    record_pipeline: Callable[..., None] | None = None
    folder: Path | None = None

    def scene_path(self) -> Path:
        """The scene file on disk (resolving a ``package://`` URL in the model package).

        Raises:
            ValueError: the device has no scene.
        """
        from workbench.core.models import resolve_package_url

        if self.scene is None:
            raise ValueError(f"device {self.name!r} declares no scene file.")
        if self.scene.startswith("package://"):
            return resolve_package_url(self.scene)
        path = Path(self.scene)
        if not path.is_absolute() and self.folder is not None:
            path = self.folder / path
        return path


def _user_folders() -> list[Path]:
    raw = os.environ.get(DEVICE_PATH_VARIABLE, "")
    return [Path(p) for p in raw.split(os.pathsep) if p.strip()]


def _import_user_package(folder: Path) -> ModuleType:
    name = f"{_USER_NAMESPACE}.{folder.name}"
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(
        name, folder / "__init__.py", submodule_search_locations=[str(folder)]
    )
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot import the device package {folder}")
    if _USER_NAMESPACE not in sys.modules:
        namespace = ModuleType(_USER_NAMESPACE)
        namespace.__path__ = []
        sys.modules[_USER_NAMESPACE] = namespace
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[name]
        raise
    return module


def _entry(module: ModuleType, folder: Path) -> Device:
    device = getattr(module, "DEVICE", None)
    if not isinstance(device, Device):
        raise ImportError(
            f"device package {folder} has no DEVICE = workbench.core.devices.Device(...) in its "
            f"__init__.py (found {type(device).__name__}); copy a device folder's __init__.py."
        )
    if device.name != folder.name:
        raise ImportError(
            f"device package {folder}: DEVICE.name = {device.name!r} must equal the folder name "
            f"{folder.name!r}."
        )
    return Device(**{**device.__dict__, "folder": folder})


def discover_devices(extra_folders: Sequence[Path | str] = ()) -> dict[str, Device]:
    """Every device: the built-in packages, then those in the folders on
    ``WORKBENCH_DEVICE_PATH`` and in ``extra_folders`` (each a folder of device packages).

    Raises:
        ImportError: a device package without a valid ``DEVICE``, or two with one name.
    """
    found: dict[str, Device] = {}

    def add(device: Device) -> None:
        if device.name in found:
            raise ImportError(
                f"device name {device.name!r} is defined by both {found[device.name].folder} "
                f"and {device.folder}."
            )
        found[device.name] = device

    builtin = importlib.import_module(_BUILTIN_PACKAGE)
    for info in sorted(pkgutil.iter_modules(builtin.__path__), key=lambda i: i.name):
        if info.ispkg and not info.name.startswith("_"):
            module = importlib.import_module(f"{_BUILTIN_PACKAGE}.{info.name}")
            add(_entry(module, Path(module.__file__).parent))
    for root in [*_user_folders(), *map(Path, extra_folders)]:
        if not root.is_dir():
            raise FileNotFoundError(
                f"{DEVICE_PATH_VARIABLE} names {root}, which is not a folder of device packages."
            )
        for folder in sorted(p for p in root.iterdir() if (p / "__init__.py").is_file()):
            if not folder.name.startswith("_"):
                add(_entry(_import_user_package(folder), folder))
    return found


def get_device(name: str) -> Device:
    """The device called ``name`` (``-`` and ``_`` are the same).

    Raises:
        ValueError: for an unknown name, listing the devices and close matches.
    """
    devices = discover_devices()
    key = name.replace("-", "_")
    if key not in devices:
        raise ValueError(unknown_name_message("device", name, list(devices)))
    return devices[key]
