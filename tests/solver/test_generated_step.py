"""The generated Dormand-Prince step (``src/rapidmove/solver/_dop853.py``) is what its generator,
``tools/gen_dop853.py``, writes today: an edit of the generator (or of the file by hand) that was
not followed by a regeneration fails here."""

import importlib.util

from conftest import REPO

GENERATED = REPO / "src" / "rapidmove" / "solver" / "_dop853.py"


def test_dop853_step_is_generated_by_the_tool(tmp_path):
    spec = importlib.util.spec_from_file_location("gen_dop853", REPO / "tools" / "gen_dop853.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    gen.OUT = tmp_path / GENERATED.name  # the generator writes here instead of into src/
    gen.main()
    assert gen.OUT.read_text() == GENERATED.read_text(), (
        "src/rapidmove/solver/_dop853.py is stale: run python tools/gen_dop853.py")
