"""Every registered device, run the same way (like dm_control's suite test): default build,
1 s simulated, finite state, the same numbers twice and with Meshcat attached. The toy device
under ``tests/toy_devices/`` is found by discovery alone: adding a device is adding a folder."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest
from pydrake.geometry import Meshcat
from pydrake.systems.analysis import Simulator

from workbench.core.cli import main
from workbench.core.devices import (
    DEVICE_PATH_VARIABLE,
    BuiltDevice,
    Device,
    discover_devices,
    get_device,
)
from workbench.core.viewer import view_device

TOY_FOLDER = Path(__file__).resolve().parent / "toy_devices"
BUILTIN = {"frog", "softdelta", "softgripper", "softhandler", "haptic_hand", "bcl13", "ffa_hand"}
DEVICES = discover_devices(extra_folders=[TOY_FOLDER])


def _simulate(device: Device, seconds: float = 1.0, meshcat: Meshcat | None = None):
    """(built device, the full diagram state after ``seconds`` [s] of the default build)."""
    built = device.build(meshcat=meshcat)
    assert isinstance(built, BuiltDevice)
    simulator = Simulator(built.diagram)
    context = simulator.get_mutable_context()
    if built.prepare is not None:
        built.prepare(context)
    simulator.Initialize()
    simulator.AdvanceTo(seconds)
    parts = [context.get_continuous_state_vector().CopyToVector()]
    parts += [
        context.get_discrete_state(i).value() for i in range(context.num_discrete_state_groups())
    ]
    plant_state = built.plant.GetPositionsAndVelocities(built.plant.GetMyContextFromRoot(context))
    return built, np.concatenate([*parts, plant_state])


@pytest.fixture(scope="module")
def meshcat() -> Meshcat:
    return Meshcat()


def test_the_seven_devices_and_the_toy_are_registered() -> None:
    assert set(discover_devices()) == BUILTIN
    assert set(DEVICES) == BUILTIN | {"toy_finger"}
    for name, device in DEVICES.items():
        assert device.name == name and device.folder is not None and device.folder.name == name
        assert device.paper or name == "toy_finger"


@pytest.mark.parametrize("name", sorted(DEVICES))
def test_default_build_runs_one_second_deterministically(name: str, meshcat: Meshcat) -> None:
    device = DEVICES[name]
    built, state = _simulate(device)
    free = [
        built.diagram.get_input_port(i).get_name() for i in range(built.diagram.num_input_ports())
    ]
    assert state.size > 0 and np.all(np.isfinite(state)), f"{name}: non-finite state"
    _, again = _simulate(device)
    assert np.array_equal(state, again), f"{name}: a second run differs"
    _, viewed = _simulate(device, meshcat=meshcat)
    assert np.array_equal(state, viewed), f"{name}: visualising changes the numbers"
    assert built.prepare is not None or not free, f"{name}: free inputs {free} and no prepare"


@pytest.mark.parametrize("name", sorted(DEVICES))
def test_default_params_are_valid_and_frozen(name: str) -> None:
    params = DEVICES[name].params()
    with pytest.raises(AttributeError):
        params.__setattr__(next(iter(params.__dataclass_fields__)), None)


def test_toy_finger_rings_at_the_linearised_frequency() -> None:
    """Hand calculation: a uniform rod (m, L) hinged at its end, upright, spring k about the
    hinge: I = m L^2 / 3, restoring stiffness k - m g L / 2, so omega = sqrt((k - m g L/2) / I);
    with c = 1e-4 N m s/rad the damping ratio is 0.058 and the damped period differs from
    2 pi / omega by 0.2 %. The simulated zero crossings give the period within 3 %."""
    device = DEVICES["toy_finger"]
    p = device.params()
    built = device.build()
    simulator = Simulator(built.diagram)
    plant_context = built.plant.GetMyContextFromRoot(simulator.get_mutable_context())
    times, angles = [], []
    for t in np.arange(0.002, 0.6, 0.002):
        simulator.AdvanceTo(t)
        times.append(t)
        angles.append(built.plant.GetPositions(plant_context)[0])
    angles = np.array(angles)
    crossings = np.array(times)[1:][np.diff(np.sign(angles)) != 0]
    period = 2 * float(np.mean(np.diff(crossings)))
    inertia = p.mass * p.length**2 / 3
    omega = math.sqrt((p.stiffness - p.mass * 9.81 * p.length / 2) / inertia)
    assert period == pytest.approx(2 * math.pi / omega, rel=0.03)
    assert abs(angles[-1]) < p.initial_angle / 2  # and it decays


def test_a_folder_on_the_device_path_is_registered(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    monkeypatch.setenv(DEVICE_PATH_VARIABLE, str(TOY_FOLDER))
    assert get_device("toy-finger").name == "toy_finger"  # either spelling
    assert main(["list", "--devices"]) == 0
    listed = capsys.readouterr().out
    assert "toy_finger" in listed and all(name in listed for name in BUILTIN)
    out = view_device("toy_finger", record=tmp_path / "toy.html", duration=0.3)
    assert out is not None and "rod" in out.read_text(encoding="utf-8")


def test_bad_device_folders_get_clear_errors(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    (tmp_path / "no_entry").mkdir()
    (tmp_path / "no_entry" / "__init__.py").write_text('"""No DEVICE here."""\n')
    with pytest.raises(ImportError, match=r"has no DEVICE = workbench.core.devices.Device"):
        discover_devices(extra_folders=[tmp_path])
    twin = tmp_path / "twin"
    shutil.copytree(TOY_FOLDER / "toy_finger", twin / "toy_finger")
    with pytest.raises(ImportError, match=r"device name 'toy_finger' is defined by both"):
        discover_devices(extra_folders=[TOY_FOLDER, twin])
    renamed = tmp_path / "renamed"
    shutil.copytree(TOY_FOLDER / "toy_finger", renamed / "other_finger")
    with pytest.raises(ImportError, match=r"must equal the folder name 'other_finger'"):
        discover_devices(extra_folders=[renamed])
    monkeypatch.setenv(DEVICE_PATH_VARIABLE, str(tmp_path / "missing"))
    with pytest.raises(FileNotFoundError, match=r"not a folder of device packages"):
        discover_devices()
    monkeypatch.delenv(DEVICE_PATH_VARIABLE)
    with pytest.raises(ValueError, match=r"unknown device 'frogg'. Did you mean 'frog'"):
        get_device("frogg")
