"""examples/notebooks/quickstart.ipynb runs headless (nbclient, Debian's ipykernel) from end to
end, so it cannot go stale: no cell fails, the frames show inline and the movie is written."""
import os
import pathlib

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

NOTEBOOK = pathlib.Path(__file__).parents[2] / "examples" / "notebooks" / "quickstart.ipynb"


def test_the_quickstart_notebook_runs(tmp_path):
    nb = nbformat.read(str(NOTEBOOK), as_version=4)
    os.environ.setdefault("PYDEVD_DISABLE_FILE_VALIDATION", "1")  # the kernel's debugger note
    nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                            resources={"metadata": {"path": str(tmp_path)}}).execute()
    outputs = [o for cell in nb.cells if cell.cell_type == "code" for o in cell.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) >= 3  # the flock, the plot, the top view
    assert (tmp_path / "out" / "quickstart.mp4").stat().st_size > 10000
    text = "".join(o.get("text", "") for o in outputs)
    assert "150 frames in out/quickstart.mp4" in text
