"""DEM gas point: the sweep's gas axes reach dem.thermal.compute_etc (vacuum column = today, exactly)."""
from __future__ import annotations

import numpy as np
import pytest

from upscale.laws import fit_law
from upscale.sweep import run_sweep
from upscale.table import load_table


def _sweep(tmp_path, name, **kw):
    spec = {"name": name, "point": "dem", "replicates": 1, "mechanics_effects": [], "stress": [1e5, 1e6],
            "packing": ["sc"], "n_particles": 27, "thermal": {"directions": "xyz"},
            "compression": {"stress_tol": 1e-6, "unbalanced_force_tol": 1e-6}}
    spec.update(kw)
    rep = run_sweep(spec, tmp_path / name, executor="serial", progress=False)
    assert rep.n_failed == 0, rep.failures
    return load_table(rep.table)


def test_dem_gas_axes_vacuum_is_today_and_pressure_raises_k(tmp_path):
    ref = _sweep(tmp_path, "vac")
    t = _sweep(tmp_path, "gas", thermal_effects=["contact-conduction", "gas-conduction"],
               gas_pressure=[None, 10.0, 1e3, 1e5], temperature=[300.0], gas={"species": "air"})
    p = t.points
    vac = np.isnan(p["gas_pressure"])
    np.testing.assert_array_equal(p["K_mean"][vac], ref.points["K_mean"])  # vacuum column = today, exactly
    for s in (1e5, 1e6):
        m = p["target_stress"] == s
        order = np.argsort(np.nan_to_num(p["gas_pressure"][m], nan=0.0))
        k = p["k_mean"][m][order]          # vacuum, 10 Pa, 1 kPa, 100 kPa
        assert np.all(np.diff(k) > 0), k
    law = fit_law(t, "interp")
    assert law.variables == ("stress", "porosity", "gas_pressure")
    assert law.source["vacuum_rows_dropped"] == 2 and law.source["state"] == {"temperature": 300.0}


def test_etc_summary_reports_the_gas_and_radiation_state_used():
    """EtcResult.summary names the gas/radiation state of the solve (its k_f(T), p, T, alpha, emissivity)."""
    import dem
    import dem.thermal as thermal

    pk = dem.LATTICES["sc"]((6, 6, 6), 2e-3, periodic=(True, True, True))
    res = dem.compress(pk, (dem.load_material("zhang2011"),), 1e5, effects=frozenset(),
                       settings=dem.CompressionSettings(stress_tol=1e-6, unbalanced_force_tol=1e-6))
    ts = thermal.ThermalSettings.from_mapping({"bc": "periodic", "directions": "xyz"})
    vac = thermal.compute_etc(res.packing, res.contacts, None, ts).summary()
    assert "gas" not in vac and "radiation" not in vac  # paths off: nothing reported
    gas = thermal.GasSettings(species="helium", pressure=2.5e3, temperature=600.0, accommodation=0.4)
    s = thermal.compute_etc(res.packing, res.contacts, None, ts,
                            effects={"contact-conduction", "gas-conduction", "radiation"},
                            path_settings={"gas-conduction": gas}).summary()
    g = s["gas"]
    assert (g["species"], g["pressure"], g["temperature"], g["accommodation"]) == ("helium", 2.5e3, 600.0, 0.4)
    assert g["k_f"] == gas.k_f and g["k_f"] == thermal.GAS_SPECIES["helium"].conductivity(600.0)
    assert g["jump_length"] == pytest.approx(gas.jump_length, rel=1e-15)
    r = s["radiation"]  # not given: the defaults were used, and are reported
    assert (r["emissivity"], r["temperature"]) == (0.9, 300.0)
    assert r["exchange"] == pytest.approx(4 * 5.670374419e-8 * 300.0 ** 3 * 0.9 / 1.1, rel=1e-9)
