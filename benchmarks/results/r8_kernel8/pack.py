import json, sys, io, contextlib, time
from granetc.cli import main
buf = io.StringIO()
t = time.time()
with contextlib.redirect_stdout(buf):
    rc = main(["pack", "--lattice", "fcc", "--cells", "2", "2", "2", "--diameter", "3e-3", "--stress", "1e5", "--out", sys.argv[1], "--json"])
m = json.loads(buf.getvalue())["mechanics"]
print(rc, m["converged"], m["n_steps"], m["unbalanced_force_ratio"], round(time.time() - t, 1))
