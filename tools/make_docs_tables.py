"""Rewrite the generated tables in docs/ from the code (tests/granetc/test_docs_tables.py checks them).

    python tools/make_docs_tables.py          # rewrite in place
    python tools/make_docs_tables.py --check  # exit 1 if a doc is stale

A generated block sits between ``<!-- generated: NAME -->`` and ``<!-- /generated: NAME -->``.
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def blocks() -> dict[str, tuple[Path, str]]:
    import json
    import sys

    from granetc.scene.describe import effects_table

    sys.path.insert(0, str(ROOT / "tools"))
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from run_examples import RESULTS, render
    from settling_time import table as settling_table

    return {"effects": (ROOT / "docs" / "scenes.md", effects_table()),
            "examples": (ROOT / "docs" / "scenes.md", render(json.loads(RESULTS.read_text()))),
            # from committed benchmark results (benchmarks/results/r11*), not from the defaults
            "settling-time": (ROOT / "docs" / "dem.md", settling_table())}


def render(text: str, name: str, body: str) -> str:
    pat = re.compile(rf"(<!-- generated: {name} -->\n).*?(<!-- /generated: {name} -->)", re.S)
    if not pat.search(text):
        raise SystemExit(f"no generated block {name!r} in the document")
    return pat.sub(lambda m: m.group(1) + body + m.group(2), text)


def main(argv: list[str]) -> int:
    stale = []
    for name, (path, body) in blocks().items():
        old = path.read_text()
        new = render(old, name, body)
        if new != old:
            stale.append(f"{path.relative_to(ROOT)} ({name})")
            if "--check" not in argv:
                path.write_text(new)
    if stale and "--check" in argv:
        print("stale generated tables: " + ", ".join(stale) + "; run python tools/make_docs_tables.py")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
