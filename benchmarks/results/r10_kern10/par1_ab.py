"""Where the 2-thread scaling goes, measurable on a loaded machine (issue 12 round 6): the bench_step FCC bed
stepped on ONE thread by the serial kernel and by the parallel kernel (its per-pair stores, the incidence gather
and the prange launches, without a second core), alternating in one process; CPU-time ratio parallel/serial.

    PYTHONPATH=. python benchmarks/results/kernel_r6/par1_ab.py N STEPS REPEATS
"""
import json
import os
import sys
import time

import numba
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", ".."))
import dem
from bench_step import fcc_bed
from dem.compress import CompressionSettings, _Engine, _mechanics_flags

n, steps, repeats = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
bed = fcc_bed(n)
mech, *_ = _mechanics_flags(("friction",))
engs = {}
for name, threads in (("serial", 1), ("parallel", 2)):
    numba.set_num_threads(threads)
    e = _Engine(bed, (dem.get_material("zhang2011"),), np.full(3, 1e5), mech,
                CompressionSettings(contact_model="hertz", wall_friction=0.3, threads=threads))
    e.wall_mode[:] = 2
    assert e.parallel == (name == "parallel")
    numba.set_num_threads(1)
    e.run_steps(5)
    engs[name] = e
print(json.dumps({"load_average_start": os.getloadavg()}), flush=True)
res = {"serial": [], "parallel": []}
for _ in range(repeats):
    for name, e in engs.items():
        t0, c0 = time.perf_counter(), time.process_time()
        e.run_steps(steps)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        res[name].append((wall, cpu))
        print(json.dumps({"n": bed.n, "kernel": name, "threads": 1, "steps": steps, "wall_s": wall, "cpu_s": cpu}), flush=True)
cr = [p[1] / s[1] for s, p in zip(res["serial"], res["parallel"])]
wr = [p[0] / s[0] for s, p in zip(res["serial"], res["parallel"])]
print(f"N={bed.n}: parallel kernel on 1 thread / serial kernel: CPU {sorted(cr)} wall {sorted(wr)}", flush=True)
print(json.dumps({"load_average_end": os.getloadavg()}), flush=True)
