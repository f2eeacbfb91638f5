"""Gas pressure and temperature as sweep axes, table columns and law arguments (synthetic point).

The synthetic point's gas dependence is exact (upscale.synthetic.synthetic_k):
k = k_sigma theta^a + k_g theta^b / (1 + p_half theta / p), theta = T / T_ref, so every check
here is against a closed form or an independent interpolation (scipy's PCHIP).
"""
from __future__ import annotations

import json
import warnings

import h5py
import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator

from upscale._mapping import stable_hash
from upscale.laws import ConstantLaw, LawRangeWarning, fit_law, load_law
from upscale.laws._state import pchip_along
from upscale.point import path_settings_mappings, thermal_effects_of
from upscale.spec import SweepSpec
from upscale.sweep import run_sweep
from upscale.synthetic import synthetic_k
from upscale.table import build_table, format_table, load_table, save_table

SYN = {"gas_k": 0.3, "half_pressure": 500.0, "temperature_exponent": 0.5, "gas_temperature_exponent": 0.75}
PRESSURES = [1e2, 1e3, 1e4, 1e5]
TEMPS = [300.0, 600.0, 900.0]


def _gas_spec(**kw):
    d = {"name": "gas", "point": "synthetic", "stress": {"min": 1e3, "max": 1e5, "num": 3}, "replicates": 1,
         "gas_pressure": PRESSURES, "temperature": TEMPS, "synthetic": dict(SYN)}
    d.update(kw)
    return SweepSpec.from_mapping(d)


@pytest.fixture(scope="module")
def gas_table(tmp_path_factory):
    out = tmp_path_factory.mktemp("gas") / "sweep"
    run_sweep(_gas_spec(), out, executor="serial", progress=False)
    return load_table(out), out


# ------------------------------------------------------------------------------------ spec
def test_axes_validate_and_count():
    s = _gas_spec()
    assert s.n_points == 3 * 4 * 3 and s.n_rves == 36
    assert s.axes["gas_pressure"] == tuple(PRESSURES) and s.axes["temperature"] == tuple(TEMPS)
    for bad, msg in (([0.0], "gas_pressure must be a finite number > 0 Pa"), ([1e3, 1e3], "distinct"),
                     ([-5.0], "> 0 Pa")):
        with pytest.raises(ValueError, match=msg):
            _gas_spec(gas_pressure=bad)
    with pytest.raises(ValueError, match="temperature must be a finite number > 0 K"):
        _gas_spec(temperature=[float("nan")])
    with pytest.raises(ValueError, match="gas must be a table"):
        _gas_spec(gas=3)


def test_same_packings_across_gas_states_and_old_keys_without_gas_axes():
    lads = _gas_spec(replicates=2).ladders()
    assert len({L.key for L in lads}) == len(lads)
    by_state = {}
    for L in lads:
        assert "-g" in L.key and "-t" in L.key
        by_state.setdefault(L.index[:5] + (L.replicate,), set()).add(L.seed)
    # one seed per (non-gas axes, replicate): the columns hold the same packings
    assert all(len(v) == 1 for v in by_state.values()) and len(by_state) == 2
    plain = SweepSpec.from_mapping({"point": "synthetic", "replicates": 2})
    assert [L.key for L in plain.ladders()] == ["p0-d0-m0-r0-h0-rep0", "p0-d0-m0-r0-h0-rep1"]
    assert plain.ladders()[0].seed == _gas_spec(replicates=2).ladders()[0].seed


def test_fingerprint_is_unchanged_without_gas_axes_and_sees_them():
    plain = SweepSpec.from_mapping({"point": "synthetic"})
    d = plain.to_dict()
    for k in ("name", "gas_pressure", "temperature", "gas", "radiation"):
        d.pop(k)
    assert plain.fingerprint() == stable_hash(d)  # the fingerprint stores made before the gas axes have
    fps = {plain.fingerprint(), plain.replace(gas_pressure=(1e5,)).fingerprint(),
           plain.replace(temperature=(500.0,)).fingerprint(), plain.replace(gas={"species": "air"}).fingerprint()}
    assert len(fps) == 4


def test_dem_point_needs_the_gas_effects():
    base = {"point": "dem", "thermal_effects": ["contact-conduction"]}
    with pytest.raises(ValueError, match="gas_pressure value needs the thermal effect 'gas-conduction'"):
        SweepSpec.from_mapping({**base, "gas_pressure": [1e5]})
    with pytest.raises(ValueError, match="temperature value needs the thermal effect"):
        SweepSpec.from_mapping({**base, "temperature": [500.0]})
    with pytest.raises(ValueError, match="gas table is read only by the effect 'gas-conduction'"):
        SweepSpec.from_mapping({**base, "gas": {"species": "air"}})
    with pytest.raises(ValueError, match="radiation table is read only by the effect 'radiation'"):
        SweepSpec.from_mapping({**base, "radiation": {"emissivity": 0.8}})


def test_path_settings_come_from_the_tables_and_the_axis_values():
    task = {"thermal_effects": ["contact-conduction", "gas-conduction", "radiation"], "gas_pressure": 1e4,
            "temperature": 700.0, "gas": {"species": "helium", "pressure": 1.0}, "radiation": {"emissivity": 0.8}}
    assert path_settings_mappings(task) == {
        "gas-conduction": {"species": "helium", "pressure": 1e4, "temperature": 700.0},
        "radiation": {"emissivity": 0.8, "temperature": 700.0}}
    assert thermal_effects_of(task) == {"contact-conduction", "gas-conduction", "radiation"}
    vac = dict(task, gas_pressure=None, temperature=None)  # a vacuum column: the gas path is off
    assert path_settings_mappings(vac) == {"radiation": {"emissivity": 0.8}}
    assert thermal_effects_of(vac) == {"contact-conduction", "radiation"}
    assert path_settings_mappings({"thermal_effects": ["contact-conduction"], "gas_pressure": None,
                                   "temperature": None}) == {}


# ------------------------------------------------------------------------------------ table
def test_table_columns_units_and_exact_values(gas_table):
    t, out = gas_table
    assert list(t.axes["gas_pressure"]) == PRESSURES and list(t.axes["temperature"]) == TEMPS
    assert t.units("gas_pressure") == "Pa" and t.units("temperature") == "K"
    with h5py.File(out / "table.h5") as f:
        assert f["points/gas_pressure"].attrs["units"] == "Pa" and f["axes/temperature"].attrs["units"] == "K"
    p = t.points
    for i in range(t.n_points):
        k = synthetic_k(SYN, p["target_stress"][i], gas_pressure=p["gas_pressure"][i],
                        temperature=p["temperature"][i])
        assert p["k_mean"][i] == pytest.approx(k, rel=1e-14)
    m = t.mask(gas_pressure=1e4, temperature=600.0)
    assert m.sum() == 3 and np.all(p["gas_pressure"][m] == 1e4)
    text = format_table(t)
    assert "gas_pressure" in text and "temperature" in text


def test_old_stores_and_tables_load_with_vacuum_default_axes(tmp_path):
    out = tmp_path / "old"
    run_sweep(SweepSpec.from_mapping({"point": "synthetic", "stress": [1e4, 1e5], "replicates": 1}), out,
              executor="serial", progress=False)
    # a store written before the gas axes: 5 ladder indices in the manifest and the records
    man = json.loads((out / "sweep.json").read_text())
    for L in man["ladders"]:
        L["index"] = L["index"][:5]
    for k in ("gas_pressure", "temperature", "gas", "radiation"):
        man["spec"].pop(k)
    (out / "sweep.json").write_text(json.dumps(man))
    for f in (out / "rves").glob("*.json"):
        r = json.loads(f.read_text())
        r["index"] = r["index"][:5]
        f.write_text(json.dumps(r))
    t = build_table(out)
    assert np.all(np.isnan(t.points["gas_pressure"])) and t.points["index"].shape[1] == 8
    # a table file without the new axes
    save_table(t, tmp_path / "t.h5")
    with h5py.File(tmp_path / "t.h5", "a") as f:
        for g in ("axes", "points"):
            del f[g]["gas_pressure"], f[g]["temperature"]
        idx = f["points/index"][()][:, :6]
        del f["points/index"]
        f["points/index"] = idx
    old = load_table(tmp_path / "t.h5")
    assert old.points["index"].shape[1] == 8 and np.isnan(old.axes["temperature"][0])
    assert np.array_equal(old.points["k_mean"], t.points["k_mean"])
    assert fit_law(old, "power").validity["stress"] == (1e4, 1e5)


# ------------------------------------------------------------------------------------ laws
def test_pchip_along_is_scipys_pchip_per_query():
    rng = np.random.default_rng(3)
    xk = np.sort(rng.uniform(0, 10, 6))
    Y = rng.normal(size=(6, 40, 2))
    Y[:, :20] = np.cumsum(np.abs(Y[:, :20]), axis=0)  # half monotone, half not
    xq = rng.uniform(xk[0], xk[-1], 40)
    xq[:3] = xk[[0, 2, 5]]
    got = pchip_along(xk, Y, xq)
    for q in range(40):
        assert np.allclose(got[q], PchipInterpolator(xk, Y[:, q, :], axis=0)(xq[q]), rtol=1e-12, atol=1e-14)
    assert np.array_equal(got[:3], Y[[0, 2, 5], [0, 1, 2]])  # bit for bit at the knots


def test_interp_law_of_gas_state_exact_at_nodes_and_interpolates_as_documented(gas_table):
    t, _ = gas_table
    law = fit_law(t, "interp")
    assert law.variables == ("stress", "porosity", "temperature", "gas_pressure")
    v = law.validity
    assert v["temperature"] == (300.0, 900.0) and v["gas_pressure"] == (1e2, 1e5)
    phi = 0.36 - 0.005 * 4  # synthetic branch 0 at sigma = 1e4
    for T in TEMPS:
        for p in PRESSURES:
            assert law.k(1e4, phi, temperature=T, gas_pressure=p) == pytest.approx(
                synthetic_k(SYN, 1e4, temperature=T, gas_pressure=p), rel=1e-13)
    # between pressure nodes: PCHIP in log p of the node values; between temperatures: linear
    ps = np.geomspace(1e2, 1e5, 25)
    nodes = [synthetic_k(SYN, 1e4, temperature=600.0, gas_pressure=p) for p in PRESSURES]
    ref = PchipInterpolator(np.log(PRESSURES), nodes)(np.log(ps))
    assert np.allclose(law.k(1e4, phi, temperature=600.0, gas_pressure=ps), ref, rtol=1e-12)
    assert np.all(np.diff(law.k(1e4, phi, temperature=600.0, gas_pressure=ps)) > 0)  # the S-curve
    k450 = law.k(1e4, phi, temperature=450.0, gas_pressure=1e3)
    assert k450 == pytest.approx(0.5 * (synthetic_k(SYN, 1e4, temperature=300.0, gas_pressure=1e3)
                                        + synthetic_k(SYN, 1e4, temperature=600.0, gas_pressure=1e3)), rel=1e-13)
    # broadcasting over every argument
    K = law.K(np.array([1e3, 1e4]), phi, temperature=[[300.0], [900.0]], gas_pressure=1e3)
    assert K.shape == (2, 2, 3, 3)


def test_gas_state_ranges_are_enforced_like_stress(gas_table):
    t, _ = gas_table
    law = fit_law(t, "interp")
    phi = 0.34
    with pytest.raises(ValueError, match=r"temperature 1000 K is outside the validity range \[300, 900\] K"):
        law.K(1e4, phi, temperature=1000.0, gas_pressure=1e3)
    with pytest.raises(ValueError, match=r"gas_pressure 10 Pa is outside"):
        law.K(1e4, phi, temperature=300.0, gas_pressure=10.0)
    with pytest.raises(ValueError, match="depends on gas_pressure"):
        law.K(1e4, phi, temperature=300.0)
    with pytest.warns(LawRangeWarning, match="temperature 1000 K"):
        k = law.k(1e4, phi, temperature=1000.0, gas_pressure=1e3, clamp=True)
    assert k == law.k(1e4, phi, temperature=900.0, gas_pressure=1e3)


def test_laws_without_state_axes_refuse_them_clearly(gas_table, make_table):
    t, _ = gas_table
    one = make_table()
    for law in (fit_law(one, "interp"), fit_law(one, "power"), ConstantLaw(1.0)):
        assert law.variables == ("stress", "porosity")
        with pytest.raises(ValueError, match=f"this {law.form} law has no temperature axis"):
            law.K(1e5, 0.33, temperature=300.0)
        with pytest.raises(ValueError, match="no gas_pressure axis"):
            law.K(1e5, 0.33, gas_pressure=1e5)
    # power/series stay laws of (sigma, phi): a table with several pressures must be sliced
    with pytest.raises(ValueError, match="several gas_pressure values.*--select gas_pressure=VALUE"):
        fit_law(t, "power", {"temperature": 300.0})
    law = fit_law(t, "power", {"temperature": 300.0, "gas_pressure": 1e5})
    assert law.variables == ("stress", "porosity")
    # one value of an axis is not an argument: the law holds there, said in its source
    law = fit_law(t, "interp", {"temperature": 600.0})
    assert law.variables == ("stress", "porosity", "gas_pressure") and law.source["state"] == {"temperature": 600.0}
    assert "made at temperature = 600 K" in law.describe()


def test_vacuum_column_and_mixed_default_temperature(tmp_path):
    out = tmp_path / "s"
    run_sweep(_gas_spec(gas_pressure=[None, 1e3, 1e4], temperature=[None, 500.0]), out, executor="serial",
              progress=False)
    t = load_table(out)
    with pytest.raises(ValueError, match="temperature axis mixes the default"):
        fit_law(t, "interp")
    law = fit_law(t, "interp", {"temperature": 500.0})
    assert law.validity["gas_pressure"] == (1e3, 1e4) and law.source["vacuum_rows_dropped"] == 3
    vac = fit_law(t, "interp", {"temperature": 500.0, "gas_pressure": float("nan")})
    assert vac.variables == ("stress", "porosity")
    assert float(vac.k(1e4, 0.34)) == pytest.approx(synthetic_k(SYN, 1e4, temperature=500.0), rel=1e-13)


def test_law_file_round_trip_and_old_format(gas_table, make_table, tmp_path):
    t, _ = gas_table
    law = fit_law(t, "interp")
    law.save(tmp_path / "g.json")
    d = json.loads((tmp_path / "g.json").read_text())
    assert d["format_version"] == 2 and d["units"]["temperature"] == "K" and d["units"]["gas_pressure"] == "Pa"
    back = load_law(tmp_path / "g.json")
    q = dict(temperature=[310.0, 777.0], gas_pressure=[150.0, 3e4])
    assert np.array_equal(back.K([2e3, 5e4], 0.34, **q), law.K([2e3, 5e4], 0.34, **q))
    plain = fit_law(make_table(), "interp")
    assert "cells" not in plain.to_dict()["data"] and plain.to_dict()["format_version"] == 1


def test_cli_law_eval_and_show_with_state(gas_table, tmp_path, capsys):
    from granetc.cli import main

    t, out = gas_table
    fit_law(t, "interp").save(tmp_path / "g.json")
    assert main(["law", "eval", str(tmp_path / "g.json"), "--stress", "1e4", "--porosity", "0.34",
                 "--temperature", "300,600", "--gas-pressure", "1e3", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["temperature"] == [300.0, 600.0] and r["gas_pressure"] == [1e3, 1e3]
    assert r["k"] == pytest.approx([synthetic_k(SYN, 1e4, temperature=T, gas_pressure=1e3) for T in (300, 600)],
                                   rel=1e-13)
    assert main(["law", "eval", str(tmp_path / "g.json"), "--stress", "1e4", "--porosity", "0.34",
                 "--temperature", "300"]) == 2  # the law needs the gas pressure too
    assert "depends on gas_pressure" in capsys.readouterr().err
    assert main(["law", "show", str(tmp_path / "g.json")]) == 0
    text = capsys.readouterr().out
    assert "temperature: 300 .. 900 K" in text and "gas_pressure: 100 .. 100000 Pa" in text
    assert main(["table", "plot", str(out), "--out", str(tmp_path / "t.png")]) == 0
    assert (tmp_path / "t.png").stat().st_size > 10000
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert main(["table", "show", str(out)]) == 0
