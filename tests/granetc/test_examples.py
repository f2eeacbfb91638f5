"""Every example scene runs (reduced where needed) and its key figure is checked.

One parametrised test, as dolfinx's demo/test.py: each example goes through ``granetc run`` (via
``main([...])``) into a temporary directory and one number of its summary is asserted.
"""
from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from granetc.cli import main

ROOT = Path(__file__).resolve().parents[2]
EX = ROOT / "examples"


def _have_dolfinx() -> bool:
    """dolfinx is an optional third-party part (the bed example needs it)."""
    import importlib.util

    return importlib.util.find_spec("dolfinx") is not None


def _toml_dumps(d, prefix=""):
    """A tiny TOML writer for the reduced scenes (tables, arrays of tables, scalars, lists)."""
    def val(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, dict):
            return "{ " + ", ".join(f"{k} = {val(x)}" for k, x in v.items()) + " }"
        if isinstance(v, list):
            return "[" + ", ".join(val(x) for x in v) + "]"
        return repr(v)

    lines, tables = [], []
    for k, v in d.items():
        if isinstance(v, dict):
            tables.append((k, v))
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            tables.append((k, v))
        else:
            lines.append(f"{k} = {val(v)}")
    for k, v in tables:
        name = f"{prefix}{k}"
        if isinstance(v, list):
            for item in v:
                lines.append(f"\n[[{name}]]")
                lines += [f"{kk} = {val(x)}" for kk, x in item.items()]
        else:
            lines.append(f"\n[{name}]")
            lines += [f"{kk} = {val(x)}" for kk, x in v.items()]
    return "\n".join(lines) + "\n"


def _run(tmp_path, name, overrides=(), edit=None):
    src = EX / f"{name}.toml"
    scene = src
    if edit is not None:
        data = tomllib.loads(src.read_text())
        edit(data)
        scene = tmp_path / f"{name}.toml"
        scene.write_text(_toml_dumps(data))
    out = tmp_path / "out"
    args = ["run", str(scene), "--out", str(out), "--json"]
    for o in overrides:
        args += ["--set", o]
    rc = main(args)
    assert rc == 0
    return json.loads((out / "summary.json").read_text()), out


def check_chain(tmp_path):
    """Series circuit: T_i from the contact forces written with the packing, to 1e-9 relative."""
    import dem.io as io

    s, out = _run(tmp_path, "chain")
    pk, net, _ = io.load_packing(out / "packing.npz")
    m = tomllib.loads((EX / "chain.toml").read_text())["material"]
    mat = __import__("dem").Material.from_mapping(m)
    k, E, nu = mat.conductivity, mat.youngs_modulus, mat.poisson_ratio
    inv_ee = 2.0 * (1.0 - nu ** 2) / E

    def h_smooth(F, inv_re):
        return 2.0 * k * (3.0 * F / (4.0 * inv_re) * inv_ee) ** (1.0 / 3.0)

    r = pk.radii
    order = np.argsort(net.i)
    R = []  # resistances in series from the hot wall (x-lo) to the cold wall (x-hi)
    wl = [w for w in range(net.n_wall_contacts) if net.wall_id[w] == 0]
    wh = [w for w in range(net.n_wall_contacts) if net.wall_id[w] == 1]
    assert len(wl) == len(wh) == 1
    R.append(1.0 / h_smooth(net.wall_normal_force[wl[0]], 1.0 / r[0]))
    eta = math.sqrt(2.0) * mat.roughness  # combined RMS roughness and slope of the two surfaces (Eq. 16-17)
    slope = math.sqrt(2.0) * 0.152 * (mat.roughness * 1e6) ** 0.4
    for c in order:
        i, j, F = int(net.i[c]), int(net.j[c]), float(net.normal_force[c])
        rc = 1.0 / h_smooth(F, 1.0 / r[i] + 1.0 / r[j])
        if (i, j) == (5, 6):  # Vickers: H* = c1, R_s = 0.565 H* (eta / s) / (k F)
            rc += 0.565 * mat.vickers_microhardness * (eta / slope) / (k * F)
        R.append(rc)
    R.append(1.0 / h_smooth(net.wall_normal_force[wh[0]], 1.0 / r[-1]))
    R = np.array(R)
    q = 10.0 / R.sum()
    T_expected = 283.0 - q * np.cumsum(R)[:-1]
    T = np.array(s["temperatures"])
    np.testing.assert_allclose(T, T_expected, rtol=1e-9)
    jumps = -np.diff(T)
    assert int(np.argmax(jumps)) == 5  # the jump sits at the rough contact (spheres 6-7)
    assert s["rough_pair_jumps"]["5-6"] == pytest.approx(q * R[6], rel=1e-9)


def check_table2(tmp_path):
    """Table 2 (reduced to 8 and 64 spheres): smooth k_e the same for every n and 2.8184; rough as the paper."""
    def edit(d):
        d["cases"] = [c for c in d["cases"] if not c["name"].startswith("512")]

    s, _ = _run(tmp_path, "table2", edit=edit)
    k = {c["name"]: c["k_e"]["x"] for c in s["cases"]}
    assert k["8 smooth"] == pytest.approx(k["64 smooth"], rel=2e-3)
    assert k["8 smooth"] == pytest.approx(2.8184, rel=2e-3)
    assert k["64 rough"] < k["8 rough"] < k["8 smooth"]
    # slope_convention = "paper" in the rough cases: the paper's rough column
    assert k["8 rough"] == pytest.approx(1.9992, rel=5e-3)
    assert k["64 rough"] == pytest.approx(1.5490, rel=5e-3)


def check_default(tmp_path):
    """The demo scene as `make demo` runs it: a positive, nearly symmetric ETC tensor; all outputs written.

    (150 spheres with a 2 d border left 3 inner spheres on another platform: too few for a gradient.)
    """
    s, out = _run(tmp_path, "default")
    K = np.array(s["etc_tensor"])
    ev = np.linalg.eigvalsh(0.5 * (K + K.T))
    assert np.all(ev > 0)
    # 2000 isotropically compressed spheres: eigenvalues within 25 % of each other, nearly symmetric
    assert ev.max() / ev.min() < 1.25, ev
    assert s["thermal"]["etc_asymmetry"] < 0.02
    for f in ("summary.json", "temperature.png", "packing.vtu", "packing.npz"):
        assert (out / f).is_file(), f


def check_random_rve(tmp_path):
    """1000 random spheres at 1 MPa: an isotropic packing has a nearly isotropic tensor."""
    s, _ = _run(tmp_path, "random_rve")
    ev = np.linalg.eigvalsh(np.array(s["thermal"]["etc_symmetric"]))
    assert np.all(ev > 0) and ev.max() / ev.min() < 1.3
    assert s["thermal"]["etc_asymmetry"] < 0.05


def check_compare(tmp_path):
    """The compare example's scene on a small soft column (the 20,000-sphere reference bed takes far longer; its
    figures are in docs/scenes.md with the command): the summary keys, alpha_w helps."""
    s, out = _run(tmp_path, "compare", ["column.n=600", "column.width=0.042", 'material={preset = "zhang2011", '
                                        'youngs_modulus = 5.0e6}', "compare.bins=10", "compare.height_bins=6",
                                        "compare.wall_margin=1.5", "compare.windows=1", "compare.window_size=4.5",
                                        "compare.sweep.n_particles=200", "compare.sweep.replicates=2",
                                        # a 7-diameter column has no interior to measure the side walls'
                                        # layers against (docs/scenes.md); they are tested apart
                                        "compare.side_wall_layer=0",
                                        # the example's deposit blend: 200 spheres need a narrower cell and a
                                        # thinner slab (as tests/granetc/test_compare.py's deposits)
                                        'compare.blend_sweep.packing=[{kind = "deposit", width = 5.0, slab = 2.0}]',
                                        f"compare.cache_dir={json.dumps(str(tmp_path / 'cache'))}"])
    e = s["heat_flow_relative_error"]
    assert abs(e["with_alpha_w"]) < abs(e["without_alpha_w"])
    assert s["time_s"]["dem_only"] > 0 and s["time_s"]["law"] > 0 and s["time_s"]["multiscale_per_bed"] > 0
    assert (out / "profiles.png").is_file() and (out / "windows.png").is_file()


def check_sweep(tmp_path):
    """Smooth random packings: K ~ sigma^m with m at or a little above 1/3 (Hertz, issue 4)."""
    s, out = _run(tmp_path, "sweep")
    assert s["sweep"]["n_failed"] == 0
    law = json.loads((out / s["law"]["file"]).read_text())
    m = [p["m"] for p in law["params"]]
    assert all(0.32 < v < 0.45 for v in m), m


def check_bed_reactor(tmp_path):
    s, _ = _run(tmp_path, "bed_reactor")
    assert s["bed"]["energy_balance_error"] < 1e-6
    # a gas-filled bed: the law of T and p_gas (examples/laws/air_bed_law.json) makes it nonlinear
    assert s["bed"]["picard"]["converged"] and s["bed"]["picard"]["final_change"] < 1e-8
    assert 515.0 < s["bed"]["max_T"] < 535.0  # k ~ 0.58-0.78 W/(m K) at 1 bar, 500-526 K (see test_bed_cli)


def _branch_cells(law: dict, label: str) -> dict:
    """(T, p) -> the interp law's node data (stress, porosity, values) of branch ``label``."""
    d = law["data"]
    out = {}
    for it, T in enumerate(d["temperature"]):
        for ig, p in enumerate(d["gas_pressure"]):
            br = {b["label"]: b for b in d["cells"][it][ig]["branches"]}
            out[(T, p)] = br[label]
    return out


def check_gas_sweep(tmp_path):
    """The DEM sweep that made the reactor's law, reduced to its first packing branch and 2 x 2 (p, T) states
    (the seeds depend on the axis values, not on which other points a sweep holds): its RVEs are those of
    the shipped law, node for node."""
    from upscale.laws import load_law

    def reduce(d):
        d["sweep"]["packing"] = d["sweep"]["packing"][:1]
        d["sweep"]["gas_pressure"] = [1.0e4, 1.0e5]  # two of each: the law keeps both state axes
        d["sweep"]["temperature"] = [300.0, 900.0]

    s, out = _run(tmp_path, "gas_sweep", edit=reduce)
    assert s["sweep"]["n_failed"] == 0
    made = json.loads((out / s["law"]["file"]).read_text())
    shipped = json.loads((EX / "laws" / "air_bed_law.json").read_text())
    label = made["quality"]["branches"][0]
    assert made["quality"]["branches"] == [label] == shipped["quality"]["branches"][:1]
    got, ref = _branch_cells(made, label), _branch_cells(shipped, label)
    assert set(got) == {(T, p) for T in (300.0, 900.0) for p in (1e4, 1e5)}
    for key, b in got.items():
        for f in ("stress", "porosity", "values"):
            np.testing.assert_allclose(b[f], ref[key][f], rtol=1e-12, atol=0.0, err_msg=f"{key} {f}")
    law = load_law(out / s["law"]["file"])
    phi = got[(300.0, 1e5)]["porosity"][1]
    assert float(law.k(1e3, phi, temperature=900.0, gas_pressure=1e5)) > \
        float(law.k(1e3, phi, temperature=300.0, gas_pressure=1e5))  # k_f(T) of air rises with T


def test_shipped_gas_law_is_the_gas_sweep_scenes():
    """examples/laws/air_bed_law.json is what examples/gas_sweep.toml makes (same spec fingerprint), a law of
    (stress, porosity, T, p_gas) over the scene's axes that covers the reactor's Janssen stresses."""
    from granetc.scene.core import load_scene
    from upscale.laws import load_law

    spec = load_scene(EX / "gas_sweep.toml").sweep
    assert spec.point == "dem" and "gas-conduction" in spec.thermal_effects
    raw = json.loads((EX / "laws" / "air_bed_law.json").read_text())
    assert raw["source"]["fingerprint"] == spec.fingerprint(), \
        "examples/laws/air_bed_law.json is stale: rerun the command in examples/gas_sweep.toml"
    assert raw["source"]["sweep"] == spec.name
    assert raw["quality"]["branches"] == [p.label for p in spec.packing]
    assert raw["data"]["temperature"] == list(spec.temperature)
    assert raw["data"]["gas_pressure"] == list(spec.gas_pressure)
    law = load_law(EX / "laws" / "air_bed_law.json")
    assert law.variables == ("stress", "porosity", "temperature", "gas_pressure")
    v = law.validity
    assert tuple(v["stress"]) == (spec.stress[0], spec.stress[-1])
    assert tuple(v["temperature"]) == (300.0, 900.0) and tuple(v["gas_pressure"]) == (1e4, 3e5)
    # the reactor's mean Janssen stress, (1 + 2 K_J) sigma_v / 3, runs from the surcharge's at the top to
    # below the asymptote rho g D / (4 mu_w K_J): the law covers it without clamping in stress
    bed = tomllib.loads((EX / "bed_reactor.toml").read_text())
    st, geo = bed["stress"], bed["geometry"]
    kj = st["lateral_ratio"]
    top = st["surcharge"] * (1 + 2 * kj) / 3
    deep = st["bulk_density"] * 9.81 * 2 * geo["radius"] / (4 * st["wall_friction"] * kj) * (1 + 2 * kj) / 3
    assert v["stress"][0] <= min(top, deep) and max(top, deep) <= v["stress"][1], (top, deep, v["stress"])
    lo, hi = v["porosity"]
    assert lo < bed["porosity"]["bulk"] < hi  # the bulk porosity lies between the packing branches
    # gas: k rises along the S-curve in p and with T (k_f of air), at the bed's stress and porosity
    ks = law.k(700.0, 0.38, temperature=500.0, gas_pressure=np.geomspace(1e4, 3e5, 20))
    assert np.all(np.diff(ks) > 0)
    kt = law.k(700.0, 0.38, temperature=np.linspace(300.0, 900.0, 7), gas_pressure=1e5)
    assert np.all(np.diff(kt) > 0)


needs_dolfinx = pytest.mark.skipif(not _have_dolfinx(), reason="dolfinx (python3-dolfinx) is not installed")

EXAMPLES = [
    pytest.param("chain"),
    pytest.param("table2"),
    pytest.param("default"),
    pytest.param("random_rve", marks=pytest.mark.slow),
    pytest.param("compare", marks=[needs_dolfinx, pytest.mark.dolfinx, pytest.mark.slow]),
    pytest.param("sweep", marks=pytest.mark.slow),
    pytest.param("bed_reactor", marks=[needs_dolfinx, pytest.mark.dolfinx]),
    pytest.param("gas_sweep", marks=pytest.mark.slow),  # ~1 min (reduced: 2 packings down to 300 Pa)
]


@pytest.mark.parametrize("name", EXAMPLES)
def test_example_runs_and_its_key_figure_holds(tmp_path, monkeypatch, name):
    monkeypatch.chdir(tmp_path)
    globals()[f"check_{name}"](tmp_path)


def test_every_example_is_covered():
    names = {p.values[0] for p in EXAMPLES}
    assert {p.stem for p in EX.glob("*.toml")} <= names


@pytest.mark.slow
@pytest.mark.parametrize("name", ["chain", "default"])
def test_recorded_figures_are_what_the_examples_compute(name):
    """docs/scenes.md's examples table comes from benchmarks/results/examples.json; the examples still
    compute those figures (re-record with python tools/run_examples.py when physics or defaults change)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("run_examples", ROOT / "tools" / "run_examples.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    recorded = json.loads(mod.RESULTS.read_text())["examples"][name]["figures"]
    now = mod.run(name)["figures"]
    assert set(now) == set(recorded)
    for k, v in recorded.items():
        assert now[k] == pytest.approx(v, rel=2e-3, abs=1e-4), k
