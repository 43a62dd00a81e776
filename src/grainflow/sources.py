"""The source files of grainflow's subpackages and their hash.

``code_hash`` is the one fingerprint of code in the project: the workflow's
stages record it (``grainflow.io.provenance.CODE_OF``) and the engine's
compiled-code cache is keyed to it (``grainflow._numba``).  This module
imports nothing heavy, so the engine can use it without the I/O stack.
"""

import hashlib
from pathlib import Path

import grainflow

#: modules inside the engine package that no result depends on: its command-line tool
#: (hashed only where a stage names it; the benchmark lives in grainflow.bench)
ENGINE_TOOLS = ("dem.cli",)
#: the engine: grainflow.dem without ENGINE_TOOLS, and the one place of the Numba flags
ENGINE = ("_numba", "dem")


def source_files(name):
    """Source files of grainflow subpackage or module ``name`` ("dem", "io", "_numba")."""
    root = Path(grainflow.__file__).resolve().parent
    if not name or not all(part.isidentifier() for part in name.split(".")):
        raise ValueError(f"subpackage = {name!r} is not a module name of grainflow")
    target = root.joinpath(*name.split("."))
    if target.is_dir():
        return sorted(p for p in target.rglob("*.py") if "__pycache__" not in p.parts)
    module = target.with_suffix(".py")
    if module.is_file():
        return [module]
    raise ValueError(f"subpackage = {name!r}: no grainflow/{name} package or module; "
                     f"allowed: {sorted(p.name for p in root.iterdir() if p.is_dir() and (p / '__init__.py').exists())}")


def hashed_files(subpackages):
    """The files ``code_hash(subpackages)`` covers (sorted Paths): those of the
    named subpackages and modules, less the ENGINE_TOOLS not named themselves."""
    if isinstance(subpackages, str):
        subpackages = [subpackages]
    root = Path(grainflow.__file__).resolve().parent
    named = set(subpackages)
    left_out = {f for tool in ENGINE_TOOLS if tool not in named
                for f in [root.joinpath(*tool.split(".")).with_suffix(".py")] if f.is_file()}
    return sorted({f for name in subpackages for f in source_files(name)} - left_out)


def code_hash(subpackages):
    """sha256 (hex) over the source files of the named grainflow subpackages.

    Args:
        subpackages: iterable of names such as ``["dem", "scenes", "io", "_numba"]``
            (a str is taken as one name).  Order and duplicates do not matter.
            The engine's tools (``ENGINE_TOOLS``) count only where they are named
            themselves, so editing the benchmark never reruns a simulation.
    The hash covers each file's path relative to the package and its bytes, so
    renaming, adding or editing a source file changes it; caches do not.
    """
    root = Path(grainflow.__file__).resolve().parent
    digest = hashlib.sha256()
    for f in hashed_files(subpackages):
        digest.update(f.relative_to(root).as_posix().encode("utf-8") + b"\0")
        digest.update(f.read_bytes() + b"\0")
    return digest.hexdigest()
