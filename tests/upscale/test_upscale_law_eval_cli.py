"""granetc law eval: impossible queries are input errors; a clamped query warns in one clean line."""
import json

from granetc.cli import main
from upscale.laws import fit_law


def _law(tmp_path, make_table):
    law = fit_law(make_table(), "power", select={"packing": "random-mu0.5", "diameter": 6e-3})
    path = tmp_path / "power.json"
    law.save(path)
    return str(path)


def test_clamped_query_warns_in_one_line(tmp_path, make_table, capsys):
    law = _law(tmp_path, make_table)
    assert main(["law", "eval", law, "--stress", "1e12", "--porosity", "0.36", "--clamp", "--json"]) == 0
    out = capsys.readouterr()
    assert json.loads(out.out)["k"][0] > 0
    lines = out.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("granetc law eval: warning:"), out.err
    assert "warnings.warn" not in out.err and ".py:" not in out.err


def test_impossible_queries_are_refused_even_with_clamp(tmp_path, make_table, capsys):
    law = _law(tmp_path, make_table)
    for stress, porosity, word in (("-1e5", "0.4", "--stress"), ("1e5", "1.5", "--porosity"),
                                   ("nan", "0.4", "--stress"), ("1e5", "0", "--porosity")):
        assert main(["law", "eval", law, f"--stress={stress}", f"--porosity={porosity}", "--clamp"]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and word in err, err
