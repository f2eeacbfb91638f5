"""granetc.upscale: RVE sweeps, ETC tables, constitutive laws. Uses dem; never imports dolfinx."""
from .laws import ConductivityLaw, ConstantLaw

__all__ = ["ConductivityLaw", "ConstantLaw"]
