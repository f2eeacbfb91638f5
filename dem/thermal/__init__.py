"""granetc.dem.thermal: the thermal contact network and the ETC tensor of an RVE.

Heat paths (``paths``: conductance providers keyed by effect; the solid contact path uses
``smooth_conductance``, Eqs. 14-15, and ``rough_resistance``, Eqs. 16-19), their assembly into one
network (``assembly``), the boundary modes (``boundary``: walls, border, periodic), the heat network solvers
(sparse steady solve and explicit Eq. 8 integration), and the RVE averages (flux in two discrete
forms, best-fit gradient, ETC tensor). Importing compiles nothing.
"""
from .assembly import ThermalNetwork, assemble_network
from .boundary import BOUNDARY_MODES, BoundaryMode
from .conductance import ContactConductances, contact_conductances
from .gas import GAS_SPECIES, GasSettings, GasSpecies, zbs_conductivity
from .etc import DirectionResult, EtcResult, best_fit_gradient, compute_etc, fabric_estimate
from .paths import HEAT_PATHS, HeatPath, PathContext, PathEdges
from .paths.radiation import RadiationSettings
from .rough_resistance import ContactRoughness, hardness_coefficients, slope_from_roughness
from .settings import ThermalSettings
from .smooth_conductance import MODULUS_FORMS, inverse_effective_modulus
from .solver import HeatNetwork, TransientRecord

__all__ = [
    "ContactConductances", "contact_conductances",
    "DirectionResult", "EtcResult", "best_fit_gradient", "compute_etc", "fabric_estimate",
    "ContactRoughness", "hardness_coefficients", "slope_from_roughness",
    "ThermalSettings", "MODULUS_FORMS", "inverse_effective_modulus",
    "HeatNetwork", "TransientRecord",
    "BOUNDARY_MODES", "BoundaryMode", "HEAT_PATHS", "HeatPath", "PathContext", "PathEdges",
    "ThermalNetwork", "assemble_network",
    "GAS_SPECIES", "GasSettings", "GasSpecies", "RadiationSettings", "zbs_conductivity",
]
