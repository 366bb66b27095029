"""aniso_dem: the contact law between elastically anisotropic spheres (Mowlavi & Kamrin 2021).

Materials and their contact moduli, precomputed modulus tables, the JSON calculator's queries
and the DEM engine, from numpy arrays. SI units (Pa, m, s, kg, N). See docs/python.md.
"""

from ._aniso_dem import (
    Material,
    SimulationError,
    Table,
    World,
    builtin_materials,
    composite_moduli,
    contact,
    run_scene,
)

__all__ = [
    "Material",
    "SimulationError",
    "Table",
    "World",
    "builtin_materials",
    "composite_moduli",
    "contact",
    "run_scene",
]
