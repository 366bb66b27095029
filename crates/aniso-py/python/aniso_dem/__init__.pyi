"""Type stubs of aniso_dem (the extension module aniso_dem._aniso_dem). SI units."""

from os import PathLike
from typing import Any, Callable, Dict, List, Literal, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, "PathLike[str]"]
_Law = Literal["truncated", "adhoc"]
_Array = npt.ArrayLike
_F64 = npt.NDArray[np.float64]

class SimulationError(RuntimeError):
    """A DEM run or step that failed (a diverged state, an excessive overlap)."""

class Material:
    """A material: a named stiffness tensor with an optional density."""

    def __init__(self, name: str) -> None:
        """A built-in material (case-insensitive) or a path to a material TOML file.

        Raises ValueError with the calculator's message for an unknown name or a bad file."""
    @staticmethod
    def from_toml(path: _Path) -> "Material":
        """A material TOML file (the calculator's material format)."""
    @property
    def name(self) -> str: ...
    @property
    def symmetry(self) -> str:
        """"isotropic", "cubic", "hexagonal", "trigonal", "tetragonal", "orthorhombic",
        "monoclinic" or "triclinic"."""
    @property
    def density(self) -> Optional[float]:
        """Mass density (kg/m³), if the material gives one."""
    @property
    def stiffness(self) -> _F64:
        """The 6 × 6 Voigt stiffness matrix (Pa), a new array."""
    def e_star(self, normals: _Array, law: _Law = "truncated") -> _F64:
        """Per-body contact modulus Ẽ*_B (Pa) along each row of the (N, 3) array of
        crystal-frame directions (normalised here), computed directly (eq 37 or eq 43)."""
    def table(self, law: _Law = "truncated") -> "Table":
        """This material's table: $ANISO_DEM_TABLES, then the committed tables/; generated
        if no file is found. A damaged or mismatched file raises ValueError."""

class Table:
    """A precomputed table of one material's Ẽ*_B(n) over crystal-frame directions."""

    @staticmethod
    def load(path: _Path) -> "Table":
        """Reads a table file (cargo xtask gen-tables); a damaged file raises ValueError."""
    @property
    def law(self) -> str:
        """"truncated" or "adhoc"."""
    @property
    def material_name(self) -> str: ...
    @property
    def path(self) -> Optional[str]:
        """The file it was read from (None if generated)."""
    @property
    def max_value(self) -> float:
        """Largest node value (Pa)."""
    def lookup(self, normals: _Array, out: Optional[_F64] = None) -> _F64:
        """Ẽ*_B (Pa) at each row of the (N, 3) array of unit crystal-frame directions
        (each of unit length to 1e-9, else ValueError), in a new array or written into out
        (a C-contiguous float64 array of N entries, returned)."""
    def check(self, material: Material, law: _Law = "truncated") -> None:
        """ValueError unless the table was computed for this material and law."""

def composite_moduli(
    table1: Table,
    q1: _Array,
    normals: _Array,
    table2: Optional[Table] = None,
    q2: Optional[_Array] = None,
) -> _F64:
    """Composite moduli Ẽ* (Pa, eq 40) of N contacts: orientations q1, q2 (N, 4) as
    (w, x, y, z) unit quaternions (crystal to global), global unit normals (N, 3).
    table2=None makes body 2 rigid."""

def contact(**query: Any) -> Dict[str, Any]:
    """One query of the contact calculator (cargo xtask contact): the keyword arguments are
    its fields (material, normal or alpha and beta, law, m, n, delta, gap_x, body2, table,
    tangential), the dict holds its output fields (e_star_pa, e_star_body1_pa, force_n,
    tangential_modulus_pa, coupling, ...). A bad query
    raises ValueError with the calculator's message."""

def builtin_materials() -> List[str]:
    """The names of the built-in materials."""

def run_scene(
    path: _Path,
    out: _Path,
    steps: Optional[int] = None,
    threads: Optional[int] = None,
    restart: Optional[_Path] = None,
    callback: Optional[Callable[[Dict[str, Any]], Optional[bool]]] = None,
    every: int = 1000,
) -> Dict[str, Any]:
    """Runs a scene file as the dem binary does, writing its outputs into out; returns its
    summary.json. callback(state) is called every `every` steps with a dict (step, time,
    kinetic_energy, elastic_energy, contact_pairs, positions, velocities, orientations, ids);
    returning True ends the run there with its final outputs. A failed run raises
    SimulationError; Ctrl-C checkpoints and raises KeyboardInterrupt."""

class World:
    """A DEM world of elastically anisotropic spheres, frictionless or with Coulomb friction
    (dem-core)."""

    def __init__(
        self,
        positions: _Array,
        radii: _Array,
        densities: _Array,
        materials: Sequence[Union[Material, Table, float]],
        *,
        box_lo: Sequence[float],
        box_hi: Sequence[float],
        quaternions: Optional[_Array] = None,
        velocities: Optional[_Array] = None,
        types: Optional[_Array] = None,
        fixed: Optional[_Array] = None,
        periodic: Tuple[bool, bool, bool] = (False, False, False),
        dt: float = 1e-6,
        gravity: Sequence[float] = (0.0, 0.0, -9.81),
        gamma_n: float = 0.0,
        skin: float = 1e-4,
        max_overlap_fraction: float = 0.2,
        modulus_refresh_angle: float = 3e-4,
        rotations: bool = False,
        allow_unstable_dt: bool = False,
        friction: Optional[float] = None,
        gamma_t: float = 0.0,
        tangential: Optional[str] = None,
    ) -> None:
        """Spheres at positions (N, 3) m with radii (N,) m and densities (N,) kg/m³, of
        materials[types[i]]: a Material, a Table, or an isotropic per-body modulus (Pa).
        friction=mu (with gamma_t, N s/m, and tangential="anisotropic" (default) or "mindlin")
        turns on tangential friction as a scene file's [contact] does; it needs every material
        as a Material. Raises ValueError for a scene the engine refuses (overlaps, box,
        unstable dt) or a bad argument, naming it."""
    @staticmethod
    def from_scene(path: _Path) -> "World":
        """The world of a scene file of the scene runner (docs/scenes.md)."""
    def add_wall(
        self,
        point: Sequence[float],
        normal: Sequence[float],
        material: Optional[int] = None,
        orientation: Tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0),
        velocity: Optional[Sequence[float]] = None,
        amplitude: Optional[Sequence[float]] = None,
        frequency: Optional[float] = None,
    ) -> None:
        """A plane wall through point with unit normal into the domain: rigid or of
        materials[material]; fixed, moving at velocity, or oscillating."""
    def step(self, n: int = 1) -> None:
        """Takes n steps (SimulationError if a step fails)."""
    def run(
        self,
        steps: int,
        callback: Optional[Callable[["World"], Optional[bool]]] = None,
        every: int = 1000,
    ) -> int:
        """Takes steps steps, calling callback(world) every `every` steps; a callback
        returning True stops the run. Returns the steps taken."""
    def set_orientations(self, quaternions: _Array) -> None: ...
    @property
    def positions(self) -> _F64: ...
    @property
    def velocities(self) -> _F64: ...
    @property
    def angular_velocities(self) -> _F64: ...
    @property
    def orientations(self) -> _F64:
        """(N, 4) as (w, x, y, z)."""
    @property
    def forces(self) -> _F64:
        """Net force on each sphere (N, 3), gravity included."""
    @property
    def torques(self) -> _F64:
        """Torque on each sphere (N, 3), N m: friction's (zeros without friction)."""
    @property
    def wall_forces(self) -> _F64: ...
    @property
    def contact_force_sums(self) -> _F64: ...
    @property
    def radii(self) -> _F64: ...
    @property
    def masses(self) -> _F64: ...
    @property
    def types(self) -> List[int]: ...
    @property
    def ids(self) -> List[int]: ...
    @property
    def time(self) -> float: ...
    @property
    def steps_taken(self) -> int: ...
    @property
    def dt(self) -> float: ...
    @property
    def contact_pairs(self) -> int: ...
    def kinetic_energy(self) -> float: ...
    def elastic_energy(self) -> float: ...
    def potential_energy(self) -> float: ...
    def momentum(self) -> Tuple[float, float, float]: ...
    def stable_time_step(self) -> float: ...
    def __len__(self) -> int: ...
