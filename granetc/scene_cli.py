"""The ``granetc`` commands: ``run SCENE.toml``, ``scene check|new``, and one thin command per kind.

``granetc KIND ...`` builds, from its options, the same mapping a kind = KIND TOML file holds, then
validates and runs it exactly as ``granetc run`` does (:func:`granetc.scene.core.execute`), so the two
front doors share defaults, errors and results.
"""
from __future__ import annotations

import argparse
import json
import sys
import textwrap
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


def _progress(args) -> bool:
    """Progress on stderr (redrawn on a terminal, a line every few seconds otherwise) unless --quiet."""
    return not args.quiet


def _print(scene, summary: dict, args, out: Path | None) -> None:
    if summary.get("rank", 0) != 0:
        return
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        for line in summary.get("report", []):
            print(line)
        if out is not None:
            print(f"wrote {out}/")
        for f in summary.get("files", []):
            if out is None:
                print(f"wrote {f}")
    if summary.get("status", "ok") != "ok":
        print(f"WARNING: {summary['status']}", file=sys.stderr)
    sys.stdout.flush()


def _run(args) -> int:
    from .scene import describe, execute, load_scene
    from .scene.core import Scene

    scene: Scene = load_scene(_scene_path(args), args.overrides)
    if args.out:
        from .scene.schema import OutputSpec

        if scene.kind == "bed":
            import dataclasses

            bed = scene.bed.replace(output=dataclasses.replace(scene.bed.output, directory=args.out))
            scene = scene.with_sections(bed=bed)
        else:
            scene = scene.with_sections(output=OutputSpec(**{**_fields(scene.output), "dir": args.out}))
    if not (args.json or args.quiet):
        print(describe(scene), file=sys.stderr)
    summary, _ = execute(scene, "default", progress=_progress(args))
    _print(scene, summary, args, scene.out_dir)
    return 0 if summary.get("status", "ok") == "ok" else 1


def _fields(obj) -> dict:
    import dataclasses

    return {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)}


def _check(args) -> int:
    from .scene import describe, load_scene, plan

    scene = load_scene(_scene_path(args), args.overrides)
    if args.json:
        print(json.dumps({"ok": True, **plan(scene)}, indent=2))
    else:
        print(describe(scene))
        print("ok")
    return 0


def _new(args) -> int:
    from .scene.files import write_text
    from .scene.templates import template

    text = template(args.kind)
    if args.out in (None, "-"):
        sys.stdout.write(text)
        return 0
    out = Path(args.out)
    if out.exists() and not args.force:
        raise ValueError(f"{str(out)!r} exists; use --force to overwrite it")
    write_text(out, text)
    print(f"wrote {out} (check it with: granetc scene check {out})")
    return 0


def _kind_command(module):
    def run(args) -> int:
        from .scene import describe, execute, scene_from_mapping

        data, name, base_dir = module.scene_from_args(args)
        scene = scene_from_mapping(data, name=name, base_dir=base_dir)
        out = scene.out_dir if module.CLI_OUT_DIR else None
        if not (args.json or args.quiet) and out is not None:
            print(describe(scene), file=sys.stderr)
        summary, state = execute(scene, out, progress=_progress(args))
        code = module.finish_cli(scene, summary, state, args)
        _print(scene, summary, args, out)
        return code
    return run


def add_subcommands(sub: "argparse._SubParsersAction[argparse.ArgumentParser]") -> None:
    """Register ``run``, ``scene`` and one command per kind; each sets ``func(args) -> int``."""
    from .kinds import KINDS

    kinds = "; ".join(f"{k}: {m.SUMMARY}" for k, m in KINDS.items())
    p = sub.add_parser("run", help="run a scene file (any kind)",
                       description="Validate and run a scene (TOML). Kinds: " + kinds + ". "
                                   "Without a file, runs the built-in default scene (make demo).")
    _add_scene_args(p, optional=True)
    p.add_argument("--out", default=None, metavar="DIR", help="output directory (default: [output].dir, "
                                                              "else out_<scene name>)")
    p.add_argument("--json", action="store_true", help="print the run summary as JSON on stdout")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines on stderr")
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

    for name, module in KINDS.items():
        k = sub.add_parser(name, help=module.SUMMARY, description=textwrap.fill(module.DESCRIPTION, 100),
                           epilog=module.EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
        module.add_arguments(k)
        k.set_defaults(func=_kind_command(module))
