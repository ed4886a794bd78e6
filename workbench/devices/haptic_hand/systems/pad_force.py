"""Normal contact force on sensor pads, from the plant's contact results (point contact)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import GeometryId
from pydrake.multibody.plant import ContactResults
from pydrake.systems.framework import BasicVector, Context, InputPort, LeafSystem, OutputPort

__all__ = ["PadForce"]


class PadForce(LeafSystem):
    """The compressive normal force on each of n pad geometries.

    .. pydrake_system::
        name: PadForce
        input_ports:
        - contact_results
        output_ports:
        - normal_force

    ``contact_results``: the plant's ContactResults (point contact pairs). ``normal_force`` (n)
    [N]: for pad k, the sum over the point pairs that involve its geometry of |f . n|, f the
    contact force and n the pair's unit normal (both in W): the load a thin force-sensing pad
    reads (003 §II-B, the FlexiForce measures the force through its sensing area). Tangential
    (friction) components are not read.

    Args:
        pad_geometries: the n pad GeometryIds (collision geometries).
    """

    def __init__(self, pad_geometries: Sequence[GeometryId]) -> None:
        super().__init__()
        ids = list(pad_geometries)
        if not ids or not all(isinstance(g, GeometryId) for g in ids):
            raise ValueError(f"pad_geometries = {ids!r} must be a non-empty list of GeometryIds.")
        self._slot = {g: k for k, g in enumerate(ids)}
        self._n = len(ids)
        self._in = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults())
        )
        self._out = self.DeclareVectorOutputPort("normal_force", self._n, self._calc)

    def get_contact_results_input_port(self) -> InputPort:
        return self._in

    def get_normal_force_output_port(self) -> OutputPort:
        return self._out

    def _calc(self, context: Context, output: BasicVector) -> None:
        results = self._in.Eval(context)
        force = np.zeros(self._n)
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            pair = info.point_pair()
            f = np.asarray(info.contact_force())
            normal = abs(float(np.dot(f, np.asarray(pair.nhat_BA_W))))
            for geometry in (pair.id_A, pair.id_B):
                k = self._slot.get(geometry)
                if k is not None:
                    force[k] += normal
        output.SetFromVector(force)
