"""granetc.continuum: bed-scale heat conduction with dolfinx. dolfinx and gmsh are imported lazily."""

__all__: list[str] = []
