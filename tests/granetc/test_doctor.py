"""granetc doctor: versions and working parts; exit 1 when a required part is broken."""
import json

from granetc import doctor
from granetc.cli import main


def test_doctor_reports_versions_and_checks(capsys):
    assert main(["doctor", "--only", "numba compile", "--only", "dem step", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["ok"] and r["versions"]["numpy"] and r["versions"]["numba"]
    assert set(r["checks"]) == {"numba compile", "dem step"} and all(c["ok"] for c in r["checks"].values())


def test_a_broken_required_part_fails_the_doctor(monkeypatch, capsys):
    def broken():
        raise RuntimeError("kaputt")

    monkeypatch.setitem(doctor.CHECKS, "numba compile", (broken, True))
    monkeypatch.setitem(doctor.CHECKS, "mpi hello", (broken, False))
    assert main(["doctor", "--only", "numba compile", "--only", "mpi hello"]) == 1
    out = capsys.readouterr().out
    assert "FAIL numba compile: RuntimeError: kaputt" in out and "off  mpi hello" in out
