"""Regenerate compressed_500.npz: 500 polydisperse spheres (d = 4 mm, std 0.25 d) compressed by
dem.compress to 1e5 Pa between walls (zhang2011, friction). Takes a few minutes.

    PYTHONPATH=$PWD /usr/bin/python3 tests/dem/thermal/data/make_compressed.py
"""
from pathlib import Path

import dem

if __name__ == "__main__":
    mat = dem.get_material("zhang2011")
    res = dem.compress(dem.random_loose(500, 4e-3, seed=0), mat, 1e5)
    assert res.converged
    dem.io.save_packing(Path(__file__).with_name("compressed_500.npz"), res.packing, res.contacts, (mat,))
    print(res.solid_fraction, res.coordination_number, res.contacts.n_contacts)
