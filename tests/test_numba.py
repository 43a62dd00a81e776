"""grainflow._numba: the engine's compiled-code cache is keyed to all the
engine's sources, so an edit in a file a kernel compiles in is never run stale."""

import importlib
import os
import sys

import pytest

from grainflow import _numba
from grainflow.sources import ENGINE, code_hash

NO_JIT = os.environ.get("NUMBA_DISABLE_JIT") == "1"
pytestmark = pytest.mark.skipif(NO_JIT, reason="the compiled-code cache")

LAW = "import numba\n\n@numba.njit(cache=True)\ndef law(x):\n    return {factor} * x\n"
KERNEL = ("import numba\nfrom {law} import law\n\n@numba.njit(cache=True)\n"
          "def kernel(x):\n    return law(x) + 1.0\n")


def test_engine_functions_are_stamped_with_the_engine_hash():
    """A kernel's cache is fresh only for the engine's sources as they are now."""
    from grainflow.dem import kernels
    locator = kernels.advance._cache._impl.locator
    assert isinstance(locator, tuple(_numba.ENGINE_LOCATORS))
    assert locator.get_source_stamp() == _numba.engine_stamp() == code_hash(ENGINE)


def _kernel():
    """kernel() of a fresh import of kern.py, which calls law() of lawmod.py
    (both imported again, as in a new process: Numba looks in its cache)."""
    for name in ("kern", "lawmod"):
        sys.modules.pop(name, None)
    return importlib.import_module("kern").kernel


@pytest.mark.parametrize("stamped", [True, False])
def test_an_edit_in_a_file_a_kernel_calls_is_compiled_in(tmp_path, monkeypatch, stamped):
    """The kernel of kern.py compiles in law() of lawmod.py.  Edit lawmod.py
    alone: with the engine's stamp (which covers every engine file) the cached
    kernel is compiled again; with Numba's own (kern.py's bytes) the stale one
    runs, which is what the engine's stamp is for."""
    (tmp_path / "lawmod.py").write_text(LAW.format(factor="2.0"))
    (tmp_path / "kern.py").write_text(KERNEL.format(law="lawmod"))
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(sys, "dont_write_bytecode", True)  # no .pyc older than an edit
    files = {str((tmp_path / f).resolve()) for f in ("lawmod.py", "kern.py")}
    stamp = {"now": "sources 1"}
    if stamped:
        monkeypatch.setattr(_numba, "_engine_files", lambda: files)
        monkeypatch.setattr(_numba, "engine_stamp", lambda: stamp["now"])
    assert _kernel()(1.0) == 3.0
    (tmp_path / "lawmod.py").write_text(LAW.format(factor="3.0"))
    stamp["now"] = "sources 2"
    assert _kernel()(1.0) == (4.0 if stamped else 3.0)
    for name in ("kern", "lawmod"):
        sys.modules.pop(name, None)


def test_functions_outside_the_engine_keep_numba_s_locators(tmp_path, monkeypatch):
    """Other code's cached functions (a user's own kernels) are Numba's as ever."""
    (tmp_path / "lawmod.py").write_text(LAW.format(factor="2.0"))
    monkeypatch.syspath_prepend(str(tmp_path))
    sys.modules.pop("lawmod", None)
    law = importlib.import_module("lawmod").law
    assert not isinstance(law._cache._impl.locator, tuple(_numba.ENGINE_LOCATORS))
    assert law(2.0) == 4.0
    sys.modules.pop("lawmod", None)
