"""Executes the example notebooks (examples/notebooks/*.ipynb) top to bottom; any error fails.

Each runs in a Jupyter kernel started with this interpreter (sys.executable), so that it imports
the same twip as the tests: a temporary kernel spec "python3" whose argv is this interpreter comes
first on JUPYTER_PATH (the installed spec runs `python3` from PATH, which may be another Python),
and the kernel inherits this process's environment (PYTHONPATH). The working directory is the
repository root. A cell prepended to each notebook checks the kernel's interpreter and twip.
"""

import json
import os
import sys
import time
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbconvert_preprocessors = pytest.importorskip("nbconvert.preprocessors")
pytest.importorskip("ipykernel")

import twip  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOKS = sorted((ROOT / "examples" / "notebooks").glob("*.ipynb"))
CELL_TIMEOUT = 600  # [s] per cell


@pytest.fixture(scope="module")
def kernel_env(tmp_path_factory, monkeypatch_module):
    """A JUPYTER_PATH whose kernel "python3" is this interpreter."""
    d = tmp_path_factory.mktemp("jupyter")
    spec = d / "kernels" / "python3"
    spec.mkdir(parents=True)
    (spec / "kernel.json").write_text(json.dumps({
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": f"Python 3 ({sys.executable})",
        "language": "python",
    }))
    old = os.environ.get("JUPYTER_PATH")
    monkeypatch_module.setenv("JUPYTER_PATH", str(d) + (os.pathsep + old if old else ""))
    monkeypatch_module.setenv("PYDEVD_DISABLE_FILE_VALIDATION", "1")  # the kernel's debugger warning
    from jupyter_client.kernelspec import KernelSpecManager
    assert KernelSpecManager().get_kernel_spec("python3").argv[0] == sys.executable
    # The kernel sees the same twip: its package folder first on PYTHONPATH.
    monkeypatch_module.setenv("PYTHONPATH", os.pathsep.join(
        p for p in [str(Path(twip.__file__).resolve().parents[1]), os.environ.get("PYTHONPATH")] if p))
    return d


@pytest.fixture(scope="module")
def monkeypatch_module():
    mp = pytest.MonkeyPatch()
    yield mp
    mp.undo()


def test_notebooks_found():
    names = [p.name for p in NOTEBOOKS]
    assert names == ["01_open_loop_ghaffari2015.ipynb", "02_lqr_and_pid_appendix_a.ipynb",
                     "03_learn_a_balancing_policy.ipynb"], names


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_is_committed_without_outputs(path):
    nb = nbformat.read(path, as_version=4)
    for k, cell in enumerate(nb.cells):
        if cell.cell_type == "code":
            assert cell.outputs == [] and cell.execution_count is None, f"cell {k} has outputs"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_executes(path, kernel_env):
    nb = nbformat.read(path, as_version=4)
    check = nbformat.v4.new_code_cell(
        "import os, sys, twip\n"
        f"assert os.path.realpath(sys.executable) == {os.path.realpath(sys.executable)!r}, "
        "sys.executable\n"
        f"assert os.path.realpath(twip.__file__) == {os.path.realpath(twip.__file__)!r}, "
        "twip.__file__\n"
        f"assert os.path.realpath(os.getcwd()) == {os.path.realpath(ROOT)!r}, os.getcwd()")
    nb.cells.insert(0, check)
    ep = nbconvert_preprocessors.ExecutePreprocessor(timeout=CELL_TIMEOUT, kernel_name="python3")
    t0 = time.perf_counter()
    ep.preprocess(nb, {"metadata": {"path": str(ROOT)}})  # raises CellExecutionError on an error
    print(f"{path.name}: executed in {time.perf_counter() - t0:.1f} s")
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs
              if o.output_type == "error"]
    assert not errors
