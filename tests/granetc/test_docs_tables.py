"""Tables in docs/ that derive from the code are the code's current output (tools/make_docs_tables.py)."""
import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_generated_tables_are_current():
    spec = importlib.util.spec_from_file_location("make_docs_tables", ROOT / "tools" / "make_docs_tables.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    for name, (path, body) in mod.blocks().items():
        text = path.read_text()
        assert mod.render(text, name, body) == text, f"{path.name}: table {name!r} is stale; run tools/make_docs_tables.py"


def test_every_kind_effect_is_registered_in_a_layer_the_kind_runs():
    from dem.effects import EFFECTS
    from granetc.kinds import KINDS

    for name, module in KINDS.items():
        assert module.EFFECTS <= set(EFFECTS), name
        assert module.EFFECTS <= {e for e, eff in EFFECTS.items() if set(eff.layers) & set(module.LAYERS)}, name
        for attr in ("NAME", "SUMMARY", "SECTIONS", "LAYERS", "CLI_OUT_DIR", "DESCRIPTION", "EPILOG", "build", "run", "plan",
                     "default_out_dir", "template", "add_arguments", "scene_from_args", "finish_cli"):
            assert hasattr(module, attr), (name, attr)
        assert module.NAME == name
