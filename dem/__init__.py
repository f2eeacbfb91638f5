"""granetc.dem: sphere packings, contact mechanics, thermal contact network, RVE averages.

Importing this package compiles nothing and never imports dolfinx or gmsh.
"""
from . import averages, io
from .averages import coordination_number, fabric_tensor, love_weber_stress
from .column import ColumnBed, ColumnSpec, settle_column
from .compress import (CompressionResult, CompressionSettings, auto_time_step, compress, critical_time_step,
                       detect_contacts, rayleigh_wave_speed)
from .contact import CONTACT_MODELS
from .effects import EFFECTS, validate_effects
from .generate import LOOSE_SOLID_FRACTION, random_loose
from .materials import MATERIALS, Material, get_material, load_material
from .network import ContactNetwork
from .profiles import (BedHeat, Profile, WallCoefficient, WindowTensor, bed_heat, bed_profiles, in_situ_windows,
                       wall_coefficient, window_etc)
from .packing import LATTICES, WALL_NAMES, Packing, bcc, chain, fcc, simple_cubic, wall_id
from .simulate import SimulationResult, SimulationState, simulate

__all__ = [
    "EFFECTS", "validate_effects",
    "MATERIALS", "Material", "get_material", "load_material",
    "ContactNetwork",
    "LATTICES", "WALL_NAMES", "Packing", "bcc", "chain", "fcc", "simple_cubic", "wall_id",
    "CONTACT_MODELS", "CompressionResult", "CompressionSettings", "compress", "detect_contacts",
    "auto_time_step", "critical_time_step", "rayleigh_wave_speed",
    "SimulationResult", "SimulationState", "simulate",
    "random_loose", "LOOSE_SOLID_FRACTION",
    "ColumnSpec", "ColumnBed", "settle_column",
    "Profile", "bed_profiles", "BedHeat", "bed_heat", "window_etc", "in_situ_windows", "WindowTensor",
    "WallCoefficient", "wall_coefficient",
    "averages", "io", "love_weber_stress", "coordination_number", "fabric_tensor",
]
