"""Constitutive laws K(sigma, phi) built from ETC tables."""
from ._base import ConductivityLaw, ConstantLaw

__all__ = ["ConductivityLaw", "ConstantLaw"]
