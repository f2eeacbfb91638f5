"""CLI subcommands (registered by granetc.cli): ``table show|plot|build``, ``law fit|eval|show``.

Sweeps run through ``granetc sweep`` (a scene kind, granetc/kinds/sweep.py).
"""
from __future__ import annotations

import argparse
import json
import tomllib
from pathlib import Path
from typing import Any

__all__ = ["add_subcommands", "read_sweep_file", "parse_selection"]


def read_sweep_file(path: str | Path):
    """A :class:`SweepSpec` from a TOML file: its ``[sweep]`` table, or the file itself.

    A top-level ``kind = "sweep"`` (scene files) is accepted and ignored.
    """
    from .spec import SweepSpec

    p = Path(path)
    if not p.is_file():
        raise ValueError(f"sweep file {str(p)!r} does not exist")
    try:
        data = tomllib.loads(p.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{str(p)!r} is not valid TOML: {exc}") from None
    if "sweep" in data and isinstance(data["sweep"], dict):
        data = data["sweep"]
    else:
        data = dict(data)
        if data.get("kind") not in (None, "sweep"):
            raise ValueError(f"{str(p)!r} is a {data['kind']!r} scene, not a sweep")
        data.pop("kind", None)
    return SweepSpec.from_mapping(data)


def parse_selection(items: list[str] | None) -> dict[str, Any]:
    """``["diameter=6e-3", "packing=random"]`` -> ``{"diameter": 0.006, "packing": "random"}``."""
    out: dict[str, Any] = {}
    for it in items or []:
        key, sep, val = it.partition("=")
        if not sep or not key:
            raise ValueError(f"--select needs AXIS=VALUE, got {it!r}")
        try:
            out[key.strip()] = float(val)
        except ValueError:
            out[key.strip()] = val.strip()
    return out


def _floats(text: str, name: str) -> list[float]:
    try:
        return [float(x) for x in text.replace(",", " ").split()]
    except ValueError:
        raise ValueError(f"{name} must be numbers separated by commas or spaces, got {text!r}") from None


# ------------------------------------------------------------------------------------------- commands
def _cmd_table_show(args: argparse.Namespace) -> int:
    from .table import format_table, load_table

    t = load_table(args.table)
    if args.json:
        pv = t.provenance
        print(json.dumps({"provenance": pv, "points": {k: v.tolist() for k, v in t.points.items()}},
                         indent=1, default=str))
    else:
        print(format_table(t))
    return 0


def _cmd_table_plot(args: argparse.Namespace) -> int:
    from .plot import plot_table
    from .table import load_table

    t = load_table(args.table)
    if args.out:
        out = args.out
    elif Path(args.table).is_dir():
        out = str(Path(args.table) / "table.png")
    else:
        out = str(Path(args.table).with_suffix(".png"))
    plot_table(t, out, component=args.component)
    print(out)
    return 0


def _cmd_table_build(args: argparse.Namespace) -> int:
    from .store import SweepStore
    from .table import build_table, save_table

    store = SweepStore(args.dir)
    out = Path(args.out) if args.out else Path(args.dir) / "table.h5"
    save_table(build_table(store), out)
    print(out)
    return 0


def _cmd_law_fit(args: argparse.Namespace) -> int:
    from .laws import fit_law
    from .table import load_table

    opts: dict[str, Any] = {"stress_variable": args.stress_variable, "porosity_tolerance": args.porosity_tolerance,
                            "clamp": args.clamp}
    if args.form == "series":
        if args.reference_diameter is not None:
            opts["reference_diameter"] = args.reference_diameter
        if args.diameter is not None:
            opts["diameter"] = args.diameter
    elif args.reference_diameter is not None or args.diameter is not None:
        raise ValueError("--reference-diameter and --diameter apply to --form series only")
    law = fit_law(load_table(args.table), args.form, parse_selection(args.select), **opts)
    law.save(args.out)
    if args.json:
        print(json.dumps({"out": args.out, "form": law.form, "validity": law.validity, "quality": law.quality},
                         indent=1))
    else:
        print(law.describe())
        print(f"wrote {args.out}")
    return 0


def _check_queries(stress, porosity) -> None:
    """Physically impossible queries are input errors, clamped or not."""
    import numpy as np

    if not (np.all(np.isfinite(stress)) and np.all(stress > 0)):
        raise ValueError(f"--stress values must be finite and > 0 Pa (compressive), got {stress.tolist()}")
    if not (np.all(np.isfinite(porosity)) and np.all((porosity > 0) & (porosity < 1))):
        raise ValueError(f"--porosity values must be in (0, 1), got {porosity.tolist()}")


class _warnings_as_lines:
    """Warnings raised inside (a clamped query) become one clean line each on stderr, without source lines."""

    def __init__(self, prefix: str) -> None:
        import warnings

        self.prefix = prefix
        self._ctx = warnings.catch_warnings(record=True)

    def __enter__(self):
        import warnings

        self._caught = self._ctx.__enter__()
        warnings.simplefilter("always")
        return self

    def __exit__(self, *exc):
        import sys

        self._ctx.__exit__(*exc)
        for w in self._caught:
            print(f"{self.prefix}: warning: {str(w.message).splitlines()[0]}", file=sys.stderr)
        return False


def _cmd_law_eval(args: argparse.Namespace) -> int:
    import numpy as np

    from .laws import load_law

    law = load_law(args.law)
    s = np.asarray(_floats(args.stress, "--stress"))
    p = np.asarray(_floats(args.porosity, "--porosity"))
    _check_queries(s, p)
    state = {}
    if args.temperature is not None:
        state["temperature"] = np.asarray(_floats(args.temperature, "--temperature"))
    if args.gas_pressure is not None:
        state["gas_pressure"] = np.asarray(_floats(args.gas_pressure, "--gas-pressure"))
    try:
        np.broadcast(s, p, *state.values())
    except ValueError:
        raise ValueError(f"--stress ({s.size} values), --porosity ({p.size} values) and --temperature/"
                         "--gas-pressure must have the same number of values, or a single value") from None
    kw: dict[str, Any] = dict(state)
    if args.diameter is not None:
        if law.form != "series":
            raise ValueError("--diameter applies to series laws only")
        kw["diameter"] = args.diameter
    with _warnings_as_lines("granetc law eval"):
        K = law.K(s, p, clamp=args.clamp or None, **kw) if law.form != "constant" else law.K(s, p, **kw)
    sb, pb, *stb = np.broadcast_arrays(s, p, *state.values())
    K = np.broadcast_to(K, sb.shape + (3, 3))
    k = np.trace(K, axis1=-2, axis2=-1) / 3.0
    st = dict(zip(state, stb))
    if args.json:
        print(json.dumps({"form": law.form, "stress": sb.tolist(), "porosity": pb.tolist(),
                          **{n: v.tolist() for n, v in st.items()}, "k": k.tolist(), "K": K.tolist(),
                          "units": {"stress": "Pa", "temperature": "K", "gas_pressure": "Pa", "k": "W/(m K)"}},
                         indent=1))
    else:
        heads = {"temperature": "T (K)", "gas_pressure": "p_gas (Pa)"}
        print(f"{'stress (Pa)':>12} {'porosity':>9} " + "".join(f"{heads[n]:>11} " for n in st)
              + f"{'k (W/m/K)':>11} {'K_xx':>10} {'K_yy':>10} {'K_zz':>10}")
        for i in range(sb.size):
            print(f"{sb[i]:12.5g} {pb[i]:9.4f} " + "".join(f"{v[i]:11.5g} " for v in st.values())
                  + f"{k[i]:11.5g} {K[i, 0, 0]:10.5g} {K[i, 1, 1]:10.5g} {K[i, 2, 2]:10.5g}")
    return 0


def _cmd_law_show(args: argparse.Namespace) -> int:
    from .laws import load_law

    law = load_law(args.law)
    if args.json:
        print(json.dumps(law.to_dict(), indent=1))
    else:
        print(law.describe() if hasattr(law, "describe") else repr(law))
    return 0


# ------------------------------------------------------------------------------------------- parser
def add_subcommands(sub: "argparse._SubParsersAction[argparse.ArgumentParser]") -> None:
    """Register this module's subcommands; each sets ``func(args) -> int``."""
    pt = sub.add_parser("table", help="show, plot or rebuild an ETC table",
                        description="Inspect an ETC table (HDF5) written by 'granetc sweep'.")
    tsub = pt.add_subparsers(dest="table_command", metavar="ACTION", required=True)
    p = tsub.add_parser("show", help="print the table (mean ± std per grid point)")
    p.add_argument("table", help="table.h5 or a sweep output directory")
    p.add_argument("--json", action="store_true", help="print the point columns and provenance as JSON")
    p.set_defaults(func=_cmd_table_show)
    p = tsub.add_parser("plot", help="PNG: k vs stress (log-log), vs porosity, vs diameter, with error bars")
    p.add_argument("table", help="table.h5 or a sweep output directory")
    p.add_argument("--out", default=None, help="PNG path (default: next to the table)")
    p.add_argument("--component", default="k", choices=("k", "xx", "yy", "zz"),
                   help="isotropic k (default) or a diagonal component of K")
    p.set_defaults(func=_cmd_table_plot)
    p = tsub.add_parser("build", help="rebuild OUT/table.h5 from the records of a sweep directory")
    p.add_argument("dir", help="sweep output directory")
    p.add_argument("--out", default=None, help="table path (default DIR/table.h5)")
    p.set_defaults(func=_cmd_table_build)

    pl = sub.add_parser("law", help="fit, evaluate or show a constitutive law K(stress, porosity[, T, p_gas])",
                        description="Constitutive laws fitted to an ETC table.")
    lsub = pl.add_subparsers(dest="law_command", metavar="ACTION", required=True)
    from .laws import FIT_FORMS

    p = lsub.add_parser("fit", help="fit a law to a table and save it (JSON)")
    p.add_argument("table", help="table.h5 or a sweep output directory")
    p.add_argument("--form", required=True, choices=tuple(FIT_FORMS),
                   help="interp: PCHIP in log stress, linear in porosity; power: k = C stress^m per branch; "
                        "series: 1/k = G0 + n G1, n = d_ref/d (needs several diameters)")
    p.add_argument("--out", required=True, help="law file (JSON)")
    p.add_argument("--select", action="append", metavar="AXIS=VALUE",
                   help="fix an axis that has several values (diameter, material, roughness, hardness, "
                        "packing); repeatable")
    p.add_argument("--stress-variable", choices=("target", "measured"), default="target",
                   help="law argument: the sweep's target stress (default) or the measured mean stress")
    p.add_argument("--porosity-tolerance", type=float, default=0.0,
                   help="one-branch laws: accept porosity this far outside the data range")
    p.add_argument("--clamp", action="store_true", help="saved law clamps out-of-range queries with a warning")
    p.add_argument("--reference-diameter", type=float, default=None, help="series: d_ref (m), default largest d")
    p.add_argument("--diameter", type=float, default=None, help="series: default evaluation diameter (m)")
    p.add_argument("--json", action="store_true", help="print validity and fit quality as JSON")
    p.set_defaults(func=_cmd_law_fit)
    p = lsub.add_parser("eval", help="evaluate a law at stresses and porosities")
    p.add_argument("law", help="law file (JSON)")
    p.add_argument("--stress", required=True, help="stress values (Pa), comma or space separated")
    p.add_argument("--porosity", required=True, help="porosity values (-), comma or space separated")
    p.add_argument("--diameter", type=float, default=None, help="series laws: particle diameter (m)")
    p.add_argument("--temperature", default=None,
                   help="temperature values (K) for laws with a temperature axis (see 'law show')")
    p.add_argument("--gas-pressure", default=None,
                   help="gas pressure values (Pa) for laws with a gas-pressure axis (see 'law show')")
    p.add_argument("--clamp", action="store_true", help="clamp out-of-range queries (with a warning)")
    p.add_argument("--json", action="store_true", help="print K and k as JSON")
    p.set_defaults(func=_cmd_law_eval)
    p = lsub.add_parser("show", help="print a law's form, validity and fit quality")
    p.add_argument("law", help="law file (JSON)")
    p.add_argument("--json", action="store_true", help="print the whole law file")
    p.set_defaults(func=_cmd_law_show)

