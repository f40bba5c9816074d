"""docs/examples/fig4.py (the example of docs/python.md) runs on a small fig4 run and draws Fig. 4."""
import os
import subprocess
import sys

import explica
from conftest import BUILD, REPO


def test_fig4_example_draws_from_the_records(runs, tmp_path):
    png = tmp_path / "fig4.png"
    env = dict(os.environ, PYTHONPATH=str(BUILD / "python"))
    r = subprocess.run([sys.executable, REPO / "docs/examples/fig4.py", runs["fig4"], png], capture_output=True,
                       text=True, env=env, check=True)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # The table it prints holds every level and method the selections hold.
    selections = explica.to_dataframe(runs["fig4"] / "selected_theta_6.rec")
    for method in set(selections.method):
        assert method in r.stdout
    assert "wrote" in r.stdout
