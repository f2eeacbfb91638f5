"""Applies round 12's sub-check experiment to dem/compress.py (run from the repository root; revert with git checkout):
with SUBCHECK=K in the environment, _integrate steps in calls of at most K steps and evaluates the static criteria
after each (recording the first step at which they held in dem.compress.FIRST), while the official checks (phase log,
adaptive step, stop) stay every check_interval steps; the trajectory is unchanged (the same steps and final state)."""
import os
from pathlib import Path
HERE = str(Path(__file__).resolve().parent)
from pathlib import Path

p = Path("dem/compress.py")
s = p.read_text()
old = """            done, moved = stepper.run(todo)
            if phases is not None:"""
new = """            done, moved = stepper.run(min(todo, SUB) if SUB else todo)
            if SUB and steps + done < limit:
                _st = eng.state()
                if _is_static(_st, settings):
                    FIRST.setdefault(id(eng), steps + done)
            if phases is not None:"""
assert old in s
s = s.replace(old, new, 1)
s = s.replace("\ndef _integrate(", "\nimport os as _os\nSUB = int(_os.environ.get('SUBCHECK', '0'))\nFIRST = {}\n\ndef _integrate(", 1)
p.write_text(s)
