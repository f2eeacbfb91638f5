"""``granetc run SCENE.toml`` and ``granetc scene check|new`` (registered by granetc.cli)."""
from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

#: the built-in default scene (``make demo``; ``granetc run`` without a file)
DEFAULT_SCENE = Path(__file__).resolve().parent.parent / "examples" / "default.toml"


def _add_scene_args(p: argparse.ArgumentParser, optional: bool = False) -> None:
    if optional:
        p.add_argument("scene", nargs="?", default=None,
                       help=f"scene file (TOML); default: the built-in default scene ({DEFAULT_SCENE.name})")
    else:
        p.add_argument("scene", help="scene file (TOML)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scene value before validation, e.g. --set packing.n=200 "
                        "--set loading.stress=1e6 (VALUE is a TOML value); repeatable")


def _scene_path(args) -> Path:
    if args.scene is not None:
        return Path(args.scene)
    if not DEFAULT_SCENE.is_file():
        raise ValueError(f"no scene given and the default scene {str(DEFAULT_SCENE)!r} is missing")
    return DEFAULT_SCENE


def _run(args) -> int:
    from .scene import load_scene, run_scene
    from .scene.describe import describe

    scene = load_scene(_scene_path(args), args.overrides)
    if args.out:
        import dataclasses

        scene = dataclasses.replace(scene, output=dataclasses.replace(scene.output, dir=args.out))
    if not args.json:
        print(describe(scene), file=sys.stderr)
    summary = run_scene(scene, progress=not args.json and sys.stderr.isatty())
    if args.json:
        print(json.dumps(summary, indent=2, default=float))
    else:
        for line in summary.get("report", []):
            print(line)
        print(f"wrote {scene.out_dir}/")
    return 0


def _check(args) -> int:
    from .scene import load_scene
    from .scene.describe import describe, plan

    scene = load_scene(_scene_path(args), args.overrides)
    if args.json:
        print(json.dumps({"ok": True, **plan(scene)}, indent=2))
    else:
        print(describe(scene))
        print("ok")
    return 0


def _new(args) -> int:
    from .scene.templates import template

    text = template(args.kind)
    if args.out in (None, "-"):
        sys.stdout.write(text)
        return 0
    out = Path(args.out)
    if out.exists() and not args.force:
        raise ValueError(f"{str(out)!r} exists; use --force to overwrite it")
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, out)
    print(f"wrote {out} (check it with: granetc scene check {out})")
    return 0


def add_subcommands(sub: "argparse._SubParsersAction[argparse.ArgumentParser]") -> None:
    """Register ``run`` and ``scene``; each sets ``func(args) -> int``."""
    from .scene.schema import KINDS

    kinds = "; ".join(f"{k}: {v}" for k, v in KINDS.items())
    p = sub.add_parser("run", help="run a scene file (any kind)",
                       description="Validate and run a scene (TOML). Kinds: " + kinds + ". "
                                   "Without a file, runs the built-in default scene (make demo).")
    _add_scene_args(p, optional=True)
    p.add_argument("--out", default=None, metavar="DIR", help="output directory (default: [output].dir, "
                                                              "else out_<scene name>)")
    p.add_argument("--json", action="store_true", help="print the run summary as JSON on stdout")
    p.set_defaults(func=_run)

    s = sub.add_parser("scene", help="check a scene file or write a template",
                       description="Scene files: one TOML file describes a study. See docs/scenes.md.")
    ss = s.add_subparsers(dest="scene_command", metavar="SUBCOMMAND", required=True)
    c = ss.add_parser("check", help="validate a scene without running it; print the active kernels/effects",
                      description="Validate a scene (unknown keys/effects, types, units, parameters no effect "
                                  "uses) and print which kernels and arrays a run would use.")
    _add_scene_args(c)
    c.add_argument("--json", action="store_true", help="print the plan as JSON")
    c.set_defaults(func=_check)
    n = ss.add_parser("new", help="write a commented template scene",
                      description="Write a commented template of a scene kind (" + ", ".join(KINDS) + ").")
    n.add_argument("kind", help="one of: " + ", ".join(KINDS))
    n.add_argument("-o", "--out", default=None, metavar="FILE", help="write here instead of stdout")
    n.add_argument("--force", action="store_true", help="overwrite FILE if it exists")
    n.set_defaults(func=_new)
