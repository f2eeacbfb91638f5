"""The ``granetc`` console script: a tiny dispatcher over each package's subcommands."""
from __future__ import annotations

import argparse
import importlib
import logging
import os
import sys
from typing import Sequence

from . import __version__

#: each module has add_subcommands(subparsers); order is the --help order. The packages below granetc
#: (dem, upscale, continuum) never import it: this layer calls down.
SUBCOMMAND_MODULES = ("granetc.scene_cli", "upscale.cli", "granetc.doctor")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="granetc",
        description="Heat conduction in granular materials across scales: pack spheres (DEM), "
                    "compute the effective thermal conductivity of an RVE, sweep RVEs into a law "
                    "K(stress, porosity), and solve bed-scale heat conduction with it. SI units throughout.",
        epilog="Run 'granetc COMMAND --help' for the options of one command. "
               "Set GRANETC_DEBUG=1 to see tracebacks of input errors.")
    parser.add_argument("--version", action="version", version=f"granetc {__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more log output (-vv for debug)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in SUBCOMMAND_MODULES:
        importlib.import_module(name).add_subcommands(sub)
    return parser


def run(parser: argparse.ArgumentParser, argv: Sequence[str] | None = None) -> int:
    """Parse ``argv`` and run the chosen subcommand's ``func(args)``.

    Returns the exit code: argparse's for --help and usage errors, 2 for user errors (ValueError,
    OSError) with one line on stderr, 130 on Ctrl-C.
    """
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: --help (0) or a usage error (2)
        return int(exc.code or 0)
    level = logging.WARNING - 10 * min(getattr(args, "verbose", 0), 2)
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    # setuptools, which FFCx uses to compile forms, lowers the root logger to INFO while it builds; the
    # handler's own level keeps its compiler lines out unless -v/-vv asked for them
    for handler in logging.getLogger().handlers:
        handler.setLevel(level)
    try:
        return int(args.func(args) or 0)
    except (ValueError, OSError) as exc:
        if os.environ.get("GRANETC_DEBUG"):
            raise
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"granetc {args.command}: error: {msg}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("granetc: interrupted", file=sys.stderr)
        return 130


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``granetc``; returns the exit code (2 for user errors, with one line on stderr)."""
    return run(build_parser(), argv)
