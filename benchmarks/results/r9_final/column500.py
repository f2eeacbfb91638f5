import sys, time
sys.path.insert(0, 'benchmarks')
import bench_accuracy as ba
from dem.column import ColumnSpec, settle_column
mat = ba._material()
d = ColumnSpec().diameter
n = 500
spec = ColumnSpec(n=n, seed=1, width=max(15 * (n / ColumnSpec().n) ** (1 / 3), 4.0) * d)
t = time.perf_counter(); bed = settle_column(spec, mat); print(sys.argv[1], time.perf_counter() - t, dict(bed.timings), bed.info.get('stages'), flush=True)
