"""``python -m continuum bed SCENE.toml``: the bed command on its own (same as ``granetc bed``)."""
import sys

from .cli import main

sys.exit(main())
