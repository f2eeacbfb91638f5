"""CLI subcommands (registered by granetc.cli)."""
from __future__ import annotations

import argparse


def add_subcommands(sub: "argparse._SubParsersAction[argparse.ArgumentParser]") -> None:
    """Register this module's subcommands; each sets ``func(args) -> int``."""
