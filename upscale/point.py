"""The DEM point function: one packing compressed through a stress ladder, the ETC of each (p, T) state at every rung.

``dem`` is imported inside the function, so importing :mod:`upscale` never pulls
in the DEM (nor compiles anything).
"""
from __future__ import annotations

import time
from typing import Any, Callable, Mapping

import numpy as np

__all__ = ["dem_ladder", "target_stress", "deposit_ladder", "resolve_material", "path_settings_mappings", "path_settings"]


def resolve_material(spec: str | Mapping[str, Any]):  # -> dem.Material
    """A ``dem.Material`` from a preset name, a TOML/JSON path or a table of fields."""
    import dem

    if isinstance(spec, str):
        return dem.load_material(spec)
    return dem.Material.from_mapping(spec)


def _materials(task: Mapping[str, Any]):
    mat = resolve_material(task["material"])
    if task.get("roughness") is not None:
        mat = mat.replace(roughness=float(task["roughness"]))
    if task.get("hardness") is not None:
        mat = mat.replace(vickers_microhardness=float(task["hardness"]), brinell_hardness=None)
    fr = task["packing"].get("friction")
    mech = mat if fr is None else mat.replace(friction=float(fr))
    return mech, mat


def _packing(task: Mapping[str, Any]):
    import dem

    pk = task["packing"]
    periodic = tuple(bool(x) for x in task["periodic"])
    d = float(task["diameter"])
    if pk["kind"] == "random":
        kw: dict[str, Any] = {}
        if pk.get("solid_fraction") is not None:
            kw["solid_fraction"] = float(pk["solid_fraction"])
        return dem.random_loose(int(task["n_particles"]), d, diameter_std=float(task["diameter_std"]),
                                aspect=tuple(task["aspect"]), periodic=periodic, seed=int(task["seed"]), **kw)
    return dem.LATTICES[pk["kind"]](tuple(task["cells"]), 0.5 * d, periodic=periodic)


def thermal_mapping(thermal: Mapping[str, Any] | None) -> dict[str, Any]:
    """The sweep's thermal table with the sweep default ``directions = "xyz"`` (the full tensor)."""
    d = dict(thermal or {})
    d.setdefault("directions", "xyz")
    return d


def path_settings_mappings(task: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """Effect name -> settings table of the heat paths that take gas pressure or temperature.

    ``gas-conduction`` gets the sweep's ``[gas]`` table with ``pressure`` and ``temperature``
    from the task's axis values (when not None); ``radiation`` gets ``[radiation]`` with
    ``temperature``. Effects not in ``thermal_effects`` get nothing. Plain data, no dem import.
    """
    effects = set(task["thermal_effects"])
    out: dict[str, dict[str, Any]] = {}
    p, T = task.get("gas_pressure"), task.get("temperature")
    if "gas-conduction" in effects and p is not None:
        g = dict(task.get("gas") or {})
        g["pressure"] = float(p)
        if T is not None:
            g["temperature"] = float(T)
        out["gas-conduction"] = g
    if "radiation" in effects:
        r = dict(task.get("radiation") or {})
        if T is not None:
            r["temperature"] = float(T)
        out["radiation"] = r
    return out


def thermal_effects_of(task: Mapping[str, Any]) -> frozenset[str]:
    """The task's thermal effects; a vacuum column (gas_pressure None) runs without gas-conduction."""
    eff = set(task["thermal_effects"])
    if task.get("gas_pressure") is None:
        eff.discard("gas-conduction")
    return frozenset(eff)


def path_settings(task: Mapping[str, Any]) -> dict[str, Any]:
    """The ``path_settings`` argument of ``dem.thermal.compute_etc``: effect -> settings object."""
    import dem.thermal as thermal

    classes = {"gas-conduction": thermal.GasSettings, "radiation": thermal.RadiationSettings}
    return {name: classes[name].from_mapping(m) for name, m in path_settings_mappings(task).items()}


def _compressive_mean(stress_tensor: np.ndarray) -> float:
    """Mean normal stress |tr(sigma)|/3 (Pa); dem reports compressive stress as positive."""
    p = float(np.trace(stress_tensor)) / 3.0
    return abs(p)


def target_stress(mean_stress: float, stress_ratio: float = 1.0):
    """The compression target of a rung: ``mean_stress`` (Pa) itself when ``stress_ratio`` is 1 (isotropic), else
    the tensor diagonal (3 s / (1 + 2 r)) (r, r, 1) (Pa; x, y lateral, z vertical), whose mean is s and whose
    sigma_h / sigma_v is r (``SweepSpec.stress_ratio``)."""
    s, r = float(mean_stress), float(stress_ratio)
    if r == 1.0:
        return s
    return (3.0 * s / (1.0 + 2.0 * r)) * np.array([r, r, 1.0])


def dem_ladder(task: dict[str, Any], on_record: Callable[[dict[str, Any]], None],
               skip: Mapping[str, set[int]]) -> None:
    """Compress one packing through ``task["stress"]`` (ascending); at each rung, the ETC of every (p, T) state.

    The job's ladders (``task["states"]``) share the packing: it is compressed once per rung, then
    each state not yet recorded there (``skip``: ladder key -> recorded rungs) builds its heat
    network (the gas lens and radiation edges depend on p and T, the contacts do not) and solves
    it. Rungs recorded for every state are compressed (the next rung continues from their state)
    but not solved. Each state's numbers are those of a ladder computed alone.

    ``task["stress_ratio"]`` r (default 1): each rung's stress is the mean, the target (3 s / (1 + 2 r)) (r, r, 1)
    (:func:`target_stress`).

    Timings of a record: ``compress`` is the rung's compression divided among the states solved
    there (``compress_rung`` the whole of it, ``n_states`` the divisor); ``thermal`` is the state's own.
    """
    if task["packing"]["kind"] == "deposit":
        return deposit_ladder(task, on_record, skip)
    import dem
    import dem.thermal as thermal

    mech_mat, mat = _materials(task)
    packing = _packing(task)
    csettings = dem.CompressionSettings.from_mapping(task.get("compression") or {})
    tsettings = thermal.ThermalSettings.from_mapping(thermal_mapping(task.get("thermal")))
    measured = list(tsettings.axes)
    mech_effects = frozenset(task["mechanics_effects"])
    states = []
    for st in task["states"]:
        view = {"thermal_effects": task["thermal_effects"], "gas": task.get("gas"),
                "radiation": task.get("radiation"), "gas_pressure": st.get("gas_pressure"),
                "temperature": st.get("temperature")}
        # only gas/radiation sweeps pass path settings (a dem without those paths takes none)
        extra = {"path_settings": path_settings(view)} if path_settings_mappings(view) else {}
        states.append((st["key"], thermal_effects_of(view), extra, set(skip.get(st["key"], ()))))
    n = len(task["stress"])
    todo = {rung: [s for s in states if rung not in s[3]] for rung in range(n)}
    last = max((rung for rung, ss in todo.items() if ss), default=-1)
    for rung, sigma in enumerate(task["stress"]):
        if rung > last:
            break
        t0 = time.perf_counter()
        res = dem.compress(packing, (mech_mat,), target_stress(sigma, task.get("stress_ratio", 1.0)),
                           effects=mech_effects, settings=csettings)
        t_comp = time.perf_counter() - t0
        packing = res.packing
        st_tensor = np.asarray(res.stress_tensor, dtype=float)
        for key, thermal_effects, extra, _ in todo[rung]:
            t1 = time.perf_counter()
            etc = thermal.compute_etc(res.packing, res.contacts, (mat,), tsettings, effects=thermal_effects,
                                      **extra)
            t2 = time.perf_counter()
            K = np.asarray(etc.tensor, dtype=float).copy()
            # with fewer than three gradients only the measured columns of K mean anything
            unmeasured = [a for a in range(3) if a not in measured]
            K[:, unmeasured] = np.nan
            on_record({
                "ladder": key, "rung": rung, "target_stress": float(sigma),
                "stress_tensor": st_tensor.tolist(), "mean_stress": _compressive_mean(st_tensor),
                "solid_fraction": float(res.solid_fraction), "porosity": float(res.porosity),
                "coordination_number": float(res.coordination_number), "n_rattlers": int(res.n_rattlers),
                "n_particles": int(res.packing.n), "n_floating": int(etc.n_floating),
                "K": K.tolist(), "k_e": {str(k): float(v) for k, v in dict(etc.k_e).items()},
                "asymmetry": float(etc.asymmetry),
                "converged": bool(getattr(res, "converged", True)), "n_steps": int(getattr(res, "n_steps", 0)),
                "timings": {"compress": t_comp / len(todo[rung]), "compress_rung": t_comp,
                            "n_states": len(todo[rung]), "thermal": t2 - t1,
                            **{f"compress_{k}": float(v) for k, v in dict(res.timings).items()},
                            **{f"thermal_{k}": float(v) for k, v in dict(etc.timings).items()}},
            })


def _states(task: Mapping[str, Any], skip: Mapping[str, set[int]]) -> list[tuple[str, frozenset, dict, set[int]]]:
    out = []
    for st in task["states"]:
        view = {"thermal_effects": task["thermal_effects"], "gas": task.get("gas"),
                "radiation": task.get("radiation"), "gas_pressure": st.get("gas_pressure"),
                "temperature": st.get("temperature")}
        extra = {"path_settings": path_settings(view)} if path_settings_mappings(view) else {}
        out.append((st["key"], thermal_effects_of(view), extra, set(skip.get(st["key"], ()))))
    return out


def deposit_ladder(task: dict[str, Any], on_record: Callable[[dict[str, Any]], None],
                   skip: Mapping[str, set[int]]) -> None:
    """The point function of ``kind = "deposit"``: one deposit settled under gravity, each rung a lid stress.

    ``n_particles`` spheres are poured into a cell periodic in x and y (``packing.width`` mean diameters, default
    6) with a floor and settled (``dem.deposit.deposit_ladder``, friction and gravity; the packing's ``friction``
    during settling and loading); at rung k a servo lid brings the interior slab's mean stress to
    ``task["stress"][k]``. Each record is the slab's: ``stress_tensor``, ``mean_stress`` (cut-weighted
    Love-Weber, normal forces), porosity (exact caps), ``coordination_number`` (contacts with F > 0 per sphere
    in the slab), ``n_floating`` (slab spheres without one), ``n_particles`` (centres in the slab) and K
    (in-situ, the cell tiled 3 x 3; the thermal table's bc is replaced by the border of the in-situ solve),
    plus ``lid_stress``, ``lid_measured``, ``weight_stress``, ``slab`` and ``n_total``. The periodic and
    aspect fields of the sweep are not used. Rungs recorded for every state are loaded (the next rung
    continues from them) but not solved; the ladder stops after the last rung still to do.
    """
    import dem
    import dem.thermal as thermal
    from dem.deposit import DepositSpec, deposit_ladder as run, slab_etc

    mech_mat, mat = _materials(task)
    pk = task["packing"]
    spec = DepositSpec(n=int(task["n_particles"]), diameter=float(task["diameter"]),
                       diameter_std=float(task["diameter_std"]), seed=int(task["seed"]),
                       **{k: float(pk[k]) for k in ("width", "slab") if pk.get(k) is not None})
    csettings = dem.CompressionSettings.from_mapping(task.get("compression") or {})
    tsettings = thermal.ThermalSettings.from_mapping(thermal_mapping(task.get("thermal"))).replace(bc="border")
    measured = list(tsettings.axes)
    states = _states(task, skip)
    n = len(task["stress"])
    todo = {rung: [s for s in states if rung not in s[3]] for rung in range(n)}
    last = max((rung for rung, ss in todo.items() if ss), default=-1)
    if last < 0:
        return

    def on_rung(rung: int, r) -> None:
        slab = r.slab
        for key, thermal_effects, extra, _ in todo[rung]:
            t1 = time.perf_counter()
            # the solved region: floor to the top of the highest sphere (the lid), as compare's bed
            win, etc = slab_etc(r.packing, r.contacts, (mat,), slab.lo, slab.hi, settings=tsettings,
                                effects=thermal_effects, **extra)
            t2 = time.perf_counter()
            K = np.asarray(win.tensor, dtype=float).copy()
            unmeasured = [a for a in range(3) if a not in measured]
            K[:, unmeasured] = np.nan
            on_record({
                "ladder": key, "rung": rung, "target_stress": float(r.target_stress),
                "stress_tensor": np.asarray(slab.stress, float).tolist(), "mean_stress": float(slab.mean_stress),
                "solid_fraction": 1.0 - float(slab.porosity), "porosity": float(slab.porosity),
                "coordination_number": float(slab.coordination), "n_rattlers": int(slab.n_floating),
                "n_particles": int(slab.n_spheres), "n_floating": int(slab.n_floating), "n_total": int(r.packing.n),
                "K": K.tolist(), "k_e": {"xyz"[a]: float(K[a, a]) for a in measured},
                "asymmetry": float(win.asymmetry),
                "lid_stress": float(r.lid_stress), "lid_measured": float(r.lid_measured),
                "weight_stress": float(r.weight_stress), "sigma_v": float(slab.sigma_v),
                "sigma_h": float(slab.sigma_h), "slab": [float(slab.lo), float(slab.hi)],
                "surface_height": float(r.surface), "lid_corrections": int(r.lid_corrections),
                "converged": bool(r.converged), "n_steps": int(r.n_steps),
                "timings": {"compress": r.seconds / len(todo[rung]), "compress_rung": r.seconds,
                            "n_states": len(todo[rung]), "thermal": t2 - t1,
                            **{f"thermal_{k}": float(v) for k, v in dict(etc.timings).items()}},
            })

    run(spec, mech_mat, task["stress"][:last + 1], on_rung=on_rung, settings=csettings)
