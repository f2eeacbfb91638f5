import math

import numpy as np
import pytest

from dem import Material, Packing, bcc, chain, fcc, get_material, load_material, simple_cubic


def test_zhang2011_is_table1():
    m = get_material("zhang2011")
    assert (m.density, m.youngs_modulus, m.poisson_ratio) == (2.7e3, 6.89e10, 0.23)
    assert (m.conductivity, m.specific_heat, m.friction) == (1.0e2, 8.0e2, 0.5)
    assert (m.vickers_microhardness, m.roughness) == (2.3e8, 0.13e-6)


@pytest.mark.parametrize("kw, word", [({"youngs_modulus": -1e9}, "youngs_modulus"),
                                      ({"density": float("nan")}, "density"),
                                      ({"poisson_ratio": 0.5}, "poisson_ratio"),
                                      ({"brinell_hardness": 1e9, "vickers_microhardness": None}, r"Eq\. \(18\)")])
def test_material_rejects_bad_values(kw, word):
    with pytest.raises(ValueError, match=word):
        Material(**kw)


def test_material_from_mapping_rejects_typo_with_hint():
    with pytest.raises(ValueError, match="did you mean 'density'"):
        Material.from_mapping({"densty": 1.0})


def test_load_material_file(tmp_path):
    p = tmp_path / "glass.toml"
    p.write_text('youngs_modulus = 6.3e10\nconductivity = 1.0\n')
    m = load_material(str(p))
    assert m.name == "glass" and m.youngs_modulus == 6.3e10 and m.density == 2.7e3
    with pytest.raises(ValueError, match="unknown material"):
        load_material("unobtainium")


@pytest.mark.parametrize("make, per_cell, phi", [(simple_cubic, 1, math.pi / 6),
                                                  (bcc, 2, math.pi * math.sqrt(3) / 8),
                                                  (fcc, 4, math.pi / (3 * math.sqrt(2)))])
def test_periodic_lattice_solid_fraction_is_exact(make, per_cell, phi):
    p = make((3, 3, 3), 1e-3, periodic=(True, True, True))
    assert p.n == 27 * per_cell
    assert p.solid_fraction == pytest.approx(phi, rel=1e-12)


def test_lattice_spheres_touch_nearest_neighbours():
    for make in (simple_cubic, bcc, fcc):
        p = make((2, 2, 2), 1e-3)
        d = np.linalg.norm(p.positions[:, None] - p.positions[None], axis=-1)
        d[np.diag_indices(p.n)] = np.inf
        assert d.min() == pytest.approx(2e-3, rel=1e-12)


def test_chain_matches_paper_section_411():
    p = chain(11, 1e-3)
    assert p.box_lo[0] == pytest.approx(-1e-3) and p.box_hi[0] == pytest.approx(21e-3)


@pytest.mark.parametrize("kw, word", [({"radii": [-1.0]}, "radii"), ({"radii": [float("nan")]}, "radii"),
                                      ({"positions": np.zeros((0, 3)), "radii": []}, "at least one"),
                                      ({"box_lo": [-1e-4] * 3, "box_hi": [1e-4] * 3}, "smaller than the largest particle")])
def test_packing_rejects_bad_input(kw, word):
    base = dict(positions=[[0.0, 0.0, 0.0]], radii=[1e-3], box_lo=[-1e-2] * 3, box_hi=[1e-2] * 3)
    base.update(kw)
    with pytest.raises(ValueError, match=word):
        Packing(**base)
