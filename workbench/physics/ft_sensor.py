"""A six-axis force/torque sensor: the reaction wrench of one plant joint (ATI mini 45, 001)."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.tree import JointIndex
from pydrake.systems.framework import BasicVector, Context, InputPort, LeafSystem, OutputPort

__all__ = ["ForceTorqueSensor"]


class ForceTorqueSensor(LeafSystem):
    """The wrench a joint transmits, as a F/T sensor mounted in that joint reads it.

    .. pydrake_system::
        name: ForceTorqueSensor
        input_ports:
        - reaction_forces
        output_ports:
        - force
        - torque

    ``reaction_forces``: the plant's reaction-forces output (one SpatialForce per joint,
    F_CJc_Jc: on the child body C at the joint's child frame Jc, expressed in Jc). ``force`` (3)
    [N] and ``torque`` (3) [N m]: that wrench for joint ``joint_index``, i.e. what the parent
    side applies to the child side (for a weld of a gripper under a sensor: the sensor's pull on
    the gripper, gravity and contact included; tare it at rest to read interaction forces).

    Args:
        joint_index: the JointIndex of the instrumented joint (usually a weld).
    """

    def __init__(self, joint_index: JointIndex) -> None:
        super().__init__()
        if not isinstance(joint_index, JointIndex):
            raise ValueError(f"joint_index = {joint_index!r} must be a JointIndex.")
        self._joint = int(joint_index)
        self._in = self.DeclareAbstractInputPort(
            "reaction_forces", AbstractValue.Make([SpatialForce()])
        )
        self._force = self.DeclareVectorOutputPort("force", 3, self._calc_force)
        self._torque = self.DeclareVectorOutputPort("torque", 3, self._calc_torque)

    def get_input_port(self) -> InputPort:  # type: ignore[override]
        return self._in

    def get_force_output_port(self) -> OutputPort:
        return self._force

    def get_torque_output_port(self) -> OutputPort:
        return self._torque

    def _wrench(self, context: Context) -> SpatialForce:
        forces = self._in.Eval(context)
        if self._joint >= len(forces):
            raise ValueError(
                f"joint index {self._joint} is not in the {len(forces)} reaction forces."
            )
        return forces[self._joint]

    def _calc_force(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(np.asarray(self._wrench(context).translational()))

    def _calc_torque(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(np.asarray(self._wrench(context).rotational()))
