"""dem.profiles.bed_profiles with a region: the bins' volume ends at the measured free surface, or spans the
interior of the cross-section, exactly on a lattice whose surface is known."""
import math

import numpy as np
import pytest

import dem
from dem.column import free_surface_height
from dem.network import ContactNetwork
from dem.profiles import bed_profiles

R = 1e-3
D = 2 * R


def _lattice_under_a_tall_box():
    """A 6 x 4 x 5 simple cubic lattice (spheres touching, resting on the bottom) in a box 8 d tall: the free
    surface is the top of the fifth layer, 5 d above the bottom; the box's top is 3 d above it."""
    pk = dem.simple_cubic((6, 4, 5), R)
    hi = np.array(pk.box_hi, float)
    hi[2] = pk.box_lo[2] + 8 * D
    return dem.Packing(pk.positions, pk.radii, pk.box_lo, hi, pk.periodic, pk.material_ids)


def test_solid_fraction_to_the_surface_is_the_lattice_packing_fraction():
    pk = _lattice_under_a_tall_box()
    surface = free_surface_height(pk)
    assert math.isclose(surface, 5 * D, rel_tol=1e-12)
    net = ContactNetwork.empty()
    to_box = bed_profiles(pk, net, axis=0, bins=6, groups=4)["solid_fraction"]
    top = np.array(pk.box_hi, float)
    top[2] = pk.box_lo[2] + surface
    to_surface = bed_profiles(pk, net, axis=0, bins=6, groups=4, region_hi=top)["solid_fraction"]
    np.testing.assert_allclose(to_surface.mean, math.pi / 6, rtol=1e-12)
    np.testing.assert_allclose(to_box.mean, math.pi / 6 * 5 / 8, rtol=1e-12)  # the box top dilutes it
    assert np.all(to_surface.count == 4 * 5)


def test_region_across_the_side_axis_counts_only_its_spheres():
    pk = _lattice_under_a_tall_box()
    lo = np.array(pk.box_lo, float)
    hi = np.array(pk.box_hi, float)
    lo[1], hi[2] = pk.box_lo[1] + D, pk.box_lo[2] + 5 * D  # the first row across y left out
    T = pk.positions[:, 0] * 10.0 + np.where(pk.positions[:, 1] < pk.box_lo[1] + D, 100.0, 0.0)
    p = bed_profiles(pk, ContactNetwork.empty(), axis=0, bins=6, groups=1, temperatures=T, region_lo=lo,
                     region_hi=hi)
    np.testing.assert_allclose(p["solid_fraction"].mean, math.pi / 6, rtol=1e-12)
    assert np.all(p["T"].count == 3 * 5)
    np.testing.assert_allclose(p["T"].mean, (pk.box_lo[0] + D * (np.arange(6) + 0.5)) * 10.0, rtol=1e-12)
    with pytest.raises(ValueError, match="region_hi must exceed region_lo"):
        bed_profiles(pk, ContactNetwork.empty(), axis=0, bins=6, region_lo=hi, region_hi=lo)


def test_a_region_through_the_sphere_centres_takes_their_halves():
    """The region's top through the centres of the fifth layer: each of its spheres has half its volume in half a
    cell, so the solid fraction stays pi/6 (counting spheres by centre would give 5/4.5 of it)."""
    pk = _lattice_under_a_tall_box()
    top = np.array(pk.box_hi, float)
    top[2] = pk.box_lo[2] + 4.5 * D
    p = bed_profiles(pk, ContactNetwork.empty(), axis=0, bins=3, groups=1, region_hi=top)["solid_fraction"]
    np.testing.assert_allclose(p.mean, math.pi / 6, rtol=1e-12)
