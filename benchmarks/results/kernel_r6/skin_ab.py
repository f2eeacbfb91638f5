"""Verlet skin A/B (issue 12 round 6): a loose random bed (random_loose, 0.35 solid fraction) compressed by servo
walls towards 100 kPa for a fixed step count, 1 thread, skin_factor alternating in one process (the kernel does not
depend on the skin). Prints per run: stepping wall and CPU time, list builds, contacts at the end.

    PYTHONPATH=. python benchmarks/results/kernel_r6/skin_ab.py N STEPS REPEATS SKIN_FACTOR...
"""
import json
import os
import sys
import time

import numba

import dem
from dem.compress import CompressionSettings

n, steps, repeats = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
skins = [float(x) for x in sys.argv[4:]]
numba.set_num_threads(1)
bed = dem.random_loose(n, 2e-3, seed=1)
mat = (dem.get_material("zhang2011"),)
for sf in skins:  # compile / load from cache
    dem.simulate(bed, mat, steps=5, walls="servo", stress=1e5, settings=CompressionSettings(
        contact_model="hertz", threads=1, skin_factor=sf, check_interval=steps))
print(json.dumps({"load_average_start": os.getloadavg()}), flush=True)
res = {sf: [] for sf in skins}
for _ in range(repeats):
    for sf in skins:
        st = CompressionSettings(contact_model="hertz", threads=1, skin_factor=sf, check_interval=steps)
        c0 = time.process_time()
        r = dem.simulate(bed, mat, steps=steps, walls="servo", stress=1e5, settings=st)
        t = r.averages.timings
        wall = t["time_integration"] + t["neighbour_lists"]
        cpu = (time.process_time() - c0) * wall / t["total"]
        row = {"n": bed.n, "skin_factor": sf, "steps": steps, "wall_s": wall, "cpu_s": cpu,
               "neighbour_lists_s": t["neighbour_lists"], "builds": r.averages.n_neighbour_builds,
               "contacts": r.contacts.n_contacts, "solid_fraction": r.state.packing.solid_fraction}
        res[sf].append(row)
        print(json.dumps(row), flush=True)
ref = skins[0]
for sf in skins[1:]:
    cr = sorted(b["cpu_s"] / a["cpu_s"] for a, b in zip(res[ref], res[sf]))
    wr = sorted(b["wall_s"] / a["wall_s"] for a, b in zip(res[ref], res[sf]))
    print(f"skin_factor {sf} / {ref}: CPU {cr} wall {wr}", flush=True)
print(json.dumps({"load_average_end": os.getloadavg()}), flush=True)
