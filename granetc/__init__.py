"""granetc: heat conduction in granular materials across scales."""
__version__ = "0.1.0"
