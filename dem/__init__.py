"""granetc.dem: sphere packings, contact mechanics, thermal contact network, RVE averages.

Importing this package compiles nothing and never imports dolfinx or gmsh.
"""
from .effects import EFFECTS, validate_effects
from .materials import MATERIALS, Material, get_material, load_material
from .network import ContactNetwork
from .packing import LATTICES, WALL_NAMES, Packing, bcc, chain, fcc, simple_cubic, wall_id

__all__ = [
    "EFFECTS", "validate_effects",
    "MATERIALS", "Material", "get_material", "load_material",
    "ContactNetwork",
    "LATTICES", "WALL_NAMES", "Packing", "bcc", "chain", "fcc", "simple_cubic", "wall_id",
]
