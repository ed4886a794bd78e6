"""Crate scenario of 001 §V (Experiment 1): crates, apples, and the overhead perception noise.

Source: ``001_43a195cea5624a3a.txt`` (SoftHandler paper), §V.1-3 and §VI. The paper gives the
crate size (600 x 400 x 100 mm), the apples (diameter 80-95 mm, 200-280 g, 10 of them, free to
move) and the camera (Asus Xtion-Pro on the robot frame, Euclidean Cluster Extraction). It gives
neither the crate positions nor any perception numbers: those are ASSUMPTIONs, stated per field.

Frames: W is the robot frame (cage) world of ``workbench.devices.softdelta.params.delta``, origin
at the centre of the frame bottom, z up. Crate dimensions: ``length`` along x_W, ``width`` along
y_W. Crate placement (ASSUMPTION): side by side under the robot, long sides along x_W and
touching at y = 0, inside the 1 x 1 m frame (001 §III); only the half disc of radius
``workspace_radius`` on each side is reachable (about 60 % of a crate's inner floor). Use
:meth:`CrateGeometry.is_reachable` (or ``random_apples(..., reachable_only=True)``) to keep a
scene within reach. Why: ``urdf/softdelta/README.md``, "Crate scenario parameters".
"""

from __future__ import annotations

from dataclasses import dataclass

from workbench.core.quantity import count, quantity, relation, validate

#: [m] edge of the cubic frame that carries the robot, 001 §III (1 x 1 x 1 m structure). Kept
#: here (not imported from softdelta) so this module imports only workbench.core.quantity.
FRAME_SIZE: float = 1.0
#: Number of apples in Experiment 1, 001 §V.2 ("the 10 objects are disorganized").
EXPERIMENT_1_APPLES: int = 10


@dataclass(frozen=True)
class CrateGeometry:
    """Pick and place crates of 001 §V.1 in W (SI units; see the module docstring for frames).

    The outer box of a crate is ``length`` x ``width`` x ``height``; its walls and floor are
    ``wall_thickness`` and ``floor_thickness`` thick, so the inner floor is at
    z = ``floor_thickness`` above the crate's bottom, which rests on the frame bottom z = 0.

    Attributes:
        length: [m] outer size along x_W, 001 §V.1 (600 mm).
        width: [m] outer size along y_W, 001 §V.1 (400 mm).
        height: [m] outer height, 001 §V.1 (100 mm).
        wall_thickness: [m] side wall thickness (ASSUMPTION).
        floor_thickness: [m] floor thickness (ASSUMPTION).
        pick_x, pick_y: [m] centre of the pick crate in W (ASSUMPTION, module docstring).
        place_x, place_y: [m] centre of the place crate in W (ASSUMPTION, module docstring).
        workspace_radius: [m] radius of the platform's reachable disc about x = y = 0
            (ASSUMPTION, from the SoftDelta geometry of workbench.devices.softdelta.params.delta).
    """

    length: float = quantity(
        600e-3, unit="m", low=0.0, high=FRAME_SIZE, low_open=True, source="001 §V.1 (600 mm)"
    )
    width: float = quantity(
        400e-3, unit="m", low=0.0, high=FRAME_SIZE, low_open=True, source="001 §V.1 (400 mm)"
    )
    height: float = quantity(
        100e-3, unit="m", low=0.0, high=FRAME_SIZE, low_open=True, source="001 §V.1 (100 mm)"
    )
    # ASSUMPTION: 5 mm, a typical injection-moulded plastic produce crate.
    wall_thickness: float = quantity(
        5e-3, unit="m", low=0.0, high=0.05, source="ASSUMPTION: plastic produce crate"
    )
    # ASSUMPTION: 5 mm, as the walls.
    floor_thickness: float = quantity(
        5e-3, unit="m", low=0.0, high=0.05, source="ASSUMPTION: plastic produce crate"
    )
    pick_x: float = quantity(
        0.0, unit="m", low=-0.5, high=0.5, source="ASSUMPTION: side by side under the robot"
    )
    pick_y: float = quantity(
        -0.2, unit="m", low=-0.5, high=0.5, source="ASSUMPTION: side by side under the robot"
    )
    place_x: float = quantity(
        0.0, unit="m", low=-0.5, high=0.5, source="ASSUMPTION: side by side under the robot"
    )
    place_y: float = quantity(
        0.2, unit="m", low=-0.5, high=0.5, source="ASSUMPTION: side by side under the robot"
    )
    workspace_radius: float = quantity(
        0.3,
        unit="m",
        low=0.0,
        high=FRAME_SIZE / 2,
        low_open=True,
        source="ASSUMPTION: SoftDelta platform workspace "
        "(workbench.devices.softdelta.params.delta)",
    )

    def __post_init__(self) -> None:
        validate(self)

    @relation
    def _walls_leave_a_floor(self) -> str | None:
        if 2 * self.wall_thickness < min(self.length, self.width):
            return None
        return (
            f"wall_thickness = {self.wall_thickness!r} m leaves no inner floor in a "
            f"{self.length} x {self.width} m crate; it must be < "
            f"{min(self.length, self.width) / 2:g} m."
        )

    @relation
    def _floor_below_the_rim(self) -> str | None:
        if self.floor_thickness < self.height:
            return None
        return (
            f"floor_thickness = {self.floor_thickness!r} m must be below the crate height "
            f"{self.height!r} m."
        )

    @relation
    def _crates_inside_the_frame(self) -> str | None:
        half = FRAME_SIZE / 2
        for name, (cx, cy) in (("pick", self.pick_centre), ("place", self.place_centre)):
            if abs(cx) + self.length / 2 > half + 1e-12 or abs(cy) + self.width / 2 > half + 1e-12:
                return (
                    f"{name} crate centred at ({name}_x, {name}_y) = ({cx:g}, {cy:g}) m sticks "
                    f"out of the {FRAME_SIZE:g} m frame (|x| + length/2 and |y| + width/2 must "
                    f"be <= {half:g} m, 001 §III). Move it toward x = y = 0."
                )
        return None

    @relation
    def _crates_apart(self) -> str | None:
        gap_x = abs(self.pick_x - self.place_x) - self.length
        gap_y = abs(self.pick_y - self.place_y) - self.width
        if gap_x >= -1e-12 or gap_y >= -1e-12:
            return None
        return (
            f"pick crate at {self.pick_centre} m and place crate at {self.place_centre} m "
            f"overlap; their centres must differ by at least the length {self.length:g} m "
            f"along x or the width {self.width:g} m along y."
        )

    @property
    def pick_centre(self) -> tuple[float, float]:
        """[m] (x, y) of the pick crate centre in W."""
        return (self.pick_x, self.pick_y)

    @property
    def place_centre(self) -> tuple[float, float]:
        """[m] (x, y) of the place crate centre in W."""
        return (self.place_x, self.place_y)

    @property
    def floor_z(self) -> float:
        """[m] height of the inner crate floor in W (apples rest on it)."""
        return self.floor_thickness

    @property
    def inner_half_extents(self) -> tuple[float, float]:
        """[m] half of the inner floor size (along x_W, along y_W)."""
        return (self.length / 2 - self.wall_thickness, self.width / 2 - self.wall_thickness)

    def inner_bounds(self, crate: str = "pick") -> tuple[float, float, float, float]:
        """[m] (x_min, x_max, y_min, y_max) of the inner floor of ``crate`` in W.

        Args:
            crate: "pick" or "place".
        """
        if crate == "pick":
            cx, cy = self.pick_centre
        elif crate == "place":
            cx, cy = self.place_centre
        else:
            raise ValueError(f"crate = {crate!r} must be 'pick' or 'place'.")
        hx, hy = self.inner_half_extents
        return (cx - hx, cx + hx, cy - hy, cy + hy)

    def is_reachable(self, x: float, y: float) -> bool:
        """Whether the point (x, y) [m] of W lies in the platform's workspace disc (ASSUMPTION)."""
        return x * x + y * y <= self.workspace_radius**2


@dataclass(frozen=True)
class AppleSpec:
    """Apples of 001 §V.2 (Experiments 1-2): diameter 80-95 mm, mass 200-280 g.

    Samples are drawn uniformly in [min, max] (ASSUMPTION: 001 gives only the ranges). Apples
    are modelled as spheres.

    Attributes:
        diameter_min, diameter_max: [m] diameter range, 001 §V.2 (80-95 mm).
        mass_min, mass_max: [kg] mass range, 001 §V.2 (200-280 g).
        count: number of apples in the pick crate, 001 §V.2 (Experiment 1: 10).
    """

    diameter_min: float = quantity(
        80e-3, unit="m", low=0.0, high=0.4, low_open=True, source="001 §V.2 (80 mm)"
    )
    diameter_max: float = quantity(
        95e-3, unit="m", low=0.0, high=0.4, low_open=True, source="001 §V.2 (95 mm)"
    )
    mass_min: float = quantity(
        200e-3, unit="kg", low=0.0, high=5.0, low_open=True, source="001 §V.2 (200 g)"
    )
    mass_max: float = quantity(
        280e-3, unit="kg", low=0.0, high=5.0, low_open=True, source="001 §V.2 (280 g)"
    )
    count: int = count(EXPERIMENT_1_APPLES, low=1, high=1000, source="001 §V.2 (Experiment 1)")

    def __post_init__(self) -> None:
        validate(self)

    @relation
    def _diameter_range_ordered(self) -> str | None:
        if self.diameter_min <= self.diameter_max:
            return None
        return (
            f"diameter_min = {self.diameter_min!r} m exceeds diameter_max = "
            f"{self.diameter_max!r} m; pass min <= max."
        )

    @relation
    def _mass_range_ordered(self) -> str | None:
        if self.mass_min <= self.mass_max:
            return None
        return (
            f"mass_min = {self.mass_min!r} kg exceeds mass_max = {self.mass_max!r} kg; "
            "pass min <= max."
        )


@dataclass(frozen=True)
class PerceptionNoise:
    """Overhead depth camera and Euclidean Cluster Extraction of 001 §V.1 (all ASSUMPTION).

    The Asus Xtion-Pro (a PrimeSense structured-light sensor) has a depth random error of a few
    millimetres at ~1 m (it grows with the square of the range); the camera on the 1 m frame
    looks down on the crates from ~1 m.

    Attributes:
        depth_std: [m] standard deviation of the Gaussian noise on each depth sample.
        frame_position_std: [m] standard deviation of the Gaussian noise added to each component
            of a cluster frame position (lumps extrinsic calibration and object motion,
            "a moving object may cause measurement errors in the vision system", 001 §V.4).
        cluster_tolerance: [m] Euclidean Cluster Extraction distance: points closer than this
            (3-D) are in the same cluster. Objects whose gap is below roughly this merge.
        grid_spacing: [m] XY spacing h of the synthetic depth map. Keep
            ``cluster_tolerance`` > sqrt(2 r h + h^2) for the largest object radius r, or the
            steep rim of a sphere seen from above breaks into separate clusters.
        floor_margin: [m] points less than this above the crate floor are removed as floor
            (the plane-removal threshold before ECE).
        min_cluster_points: ECE minimum cluster size; smaller clusters are discarded as noise.
    """

    depth_std: float = quantity(
        2e-3, unit="m", low=0.0, high=0.05, source="ASSUMPTION: Xtion depth error ~mm at 1 m"
    )
    frame_position_std: float = quantity(
        3e-3, unit="m", low=0.0, high=0.1, source="ASSUMPTION: calibration + object motion"
    )
    # ASSUMPTION: 20 mm, the value of PCL's Euclidean Cluster Extraction tutorial. It must exceed
    # the largest 3-D step between neighbouring samples on an apple's steep rim,
    # sqrt(2 r h + h^2) = 17 mm for r = 47.5 mm and h = 3 mm, or ECE splits one apple.
    cluster_tolerance: float = quantity(
        20e-3, unit="m", low=0.0, high=0.2, low_open=True, source="ASSUMPTION: PCL ECE 2 cm"
    )
    # ASSUMPTION: 3 mm, a voxel-grid downsampled cloud (the Xtion's 640 x 480 pixels give ~2 mm
    # at ~1 m).
    grid_spacing: float = quantity(
        3e-3, unit="m", low=0.0, high=0.05, low_open=True, source="ASSUMPTION: voxel grid 3 mm"
    )
    floor_margin: float = quantity(
        10e-3, unit="m", low=0.0, high=0.1, low_open=True, source="ASSUMPTION: plane removal"
    )
    min_cluster_points: int = count(10, low=1, high=100000, source="ASSUMPTION: ECE min size")

    def __post_init__(self) -> None:
        validate(self)

    @relation
    def _clusters_can_join(self) -> str | None:
        if self.cluster_tolerance > self.grid_spacing:
            return None
        return (
            f"cluster_tolerance = {self.cluster_tolerance!r} m must exceed grid_spacing = "
            f"{self.grid_spacing!r} m, or neighbouring samples of one object never join into a "
            "cluster. Use e.g. cluster_tolerance = 2 * grid_spacing."
        )
