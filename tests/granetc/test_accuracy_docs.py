"""benchmarks/bench_accuracy.py: docs/accuracy.md renders the recorded JSON; its exact solution is exact;
two --quick runs with the same seeds give the same errors."""
import importlib.util
import json
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


def _bench():
    spec = importlib.util.spec_from_file_location("bench_accuracy", ROOT / "benchmarks" / "bench_accuracy.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("bench_accuracy", mod)
    spec.loader.exec_module(mod)
    return mod


def test_docs_table_is_the_recorded_json():
    b = _bench()
    data = json.loads(b.OUT.read_text())
    text = b.DOC.read_text()
    parts = text.split(b.MARK)
    assert len(parts) == 3, "docs/accuracy.md needs two generated-block markers"
    assert parts[1] == "\n" + b.render(data), \
        "docs/accuracy.md is stale against benchmarks/results/accuracy.json; run bench_accuracy.py --docs"
    assert set(b.SECTIONS) <= set(data), f"sections missing from the JSON: {set(b.SECTIONS) - set(data)}"
    for sec in b.SECTIONS:
        assert (ROOT / "docs" / "img" / f"accuracy_{sec}.png").is_file(), sec



def test_crossover_sentence_says_what_the_table_shows_when_the_fits_do_not_cross():
    """Without a crossing of the fitted curves in 10-1e9 the sentence reads the table's speedups (round 10's run
    printed "cheaper from no N in 10-1e9 spheres on" while multiscale was cheaper at every N)."""
    b = _bench()
    data = json.loads(b.OUT.read_text())
    c = data["crossover"]

    def sentence(n_star, speedups):
        curve = [dict(x, speedup_first_bed=v) for x, v in zip(c["curve"], speedups)]
        text = b.render({"crossover": dict(c, crossover_n_first_bed=n_star, curve=curve)})
        return text.split("is cheaper ")[1].split(";")[0]

    n = len(c["curve"])
    span = f"({c['curve'][0]['n']}–{c['curve'][-1]['n']} spheres)"
    assert sentence(float("nan"), [2.0] * n) == f"at every N of the table {span}"
    assert sentence(float("nan"), [0.5] * n) == f"at no N of the table {span}"
    assert sentence(float("nan"), [0.5] + [2.0] * (n - 1)) == "at some N of the table only"
    assert sentence(1234.4, [2.0] * n) == "from N ≈ 1234 spheres on"

def test_mesh_exact_solution_solves_the_1d_problem():
    """T(0) = T_hot, T(H) = T_cold and k dT/dz = -q everywhere (finite differences), k = C sigma^m."""
    b = _bench()
    c = b.MESH_CASE
    z = np.linspace(0.0, c["height_m"], 20001)
    T, q = b.mesh_exact(z)
    assert T[0] == pytest.approx(c["t_hot_k"], abs=1e-12)
    assert T[-1] == pytest.approx(c["t_cold_k"], abs=1e-9)
    sigma = c["s_top_pa"] + c["rho_g_pa_per_m"] * (c["height_m"] - z)
    law = b.mesh_law()
    k = np.asarray(law.k(sigma, np.full_like(z, 0.4)))
    assert np.allclose(k, c["k_at_1e5"] * (sigma / 1e5) ** c["m"], rtol=1e-12)
    flux = -0.5 * (k[1:] + k[:-1]) * np.diff(T) / np.diff(z)
    assert np.allclose(flux, q, rtol=1e-5)


def test_timing_keys_are_stripped_and_errors_kept():
    b = _bench()
    tree = {"rve_seconds": 1.0, "load": 3.0, "k": 1.1, "table": [{"fit_seconds": 2.0, "rms_error": 0.01}],
            "runs": [{"started": "x"}], "dem_only_exponent": 1.2}
    assert b.strip_timings(tree) == {"k": 1.1, "table": [{"rms_error": 0.01}]}


@pytest.mark.slow
def test_two_quick_runs_give_the_same_errors(tmp_path):
    """The whole --quick study twice (fresh RVE caches): everything but the timings is identical."""
    b = _bench()
    outs = []
    for i in range(2):
        out = tmp_path / f"run{i}" / "accuracy.json"
        assert b.main(["--quick", "--out", str(out), "--no-png", "--cache", str(tmp_path / f"cache{i}")]) == 0
        outs.append(json.loads(out.read_text()))
    a, c = (b.strip_timings(o) for o in outs)
    assert set(a) >= set(b.SECTIONS)
    assert a == c
    assert a["size"]["reference"]["k"] > 0 and np.isfinite(a["size"]["reference"]["k"])
