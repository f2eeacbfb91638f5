"""Subcommands owned by dem: ``granetc pack`` and ``granetc rve``."""
from __future__ import annotations

import argparse


def add_subcommands(sub: "argparse._SubParsersAction[argparse.ArgumentParser]") -> None:
    from . import pack_cli, rve_cli

    pack_cli.add_subcommands(sub)
    rve_cli.add_subcommands(sub)
