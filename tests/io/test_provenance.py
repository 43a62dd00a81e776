"""Provenance helpers: versions, git commit, config and code hashes."""

import re

import pytest

import grainflow
from grainflow.io import code_hash, config_hash, git_commit, versions


def test_versions_name_the_package_and_libraries():
    v = versions()
    assert v["grainflow"] == grainflow.__version__
    assert re.match(r"\d+\.\d+", v["numba"]) and re.match(r"\d+\.\d+", v["numpy"])


def test_git_commit_is_a_hash_or_none(tmp_path):
    c = git_commit()
    assert c is None or re.fullmatch(r"[0-9a-f]{40}(\+dirty)?", c)
    assert git_commit(tmp_path) is None  # not a checkout


def test_config_hash_ignores_key_order_but_not_values():
    a = {"mu": 0.5, "engine": {"dt": 1e-4, "integrator": "verlet"}}
    b = {"engine": {"integrator": "verlet", "dt": 1e-4}, "mu": 0.5}
    assert config_hash(a) == config_hash(b)
    assert config_hash(a) != config_hash({**a, "mu": 0.3})
    assert re.fullmatch(r"[0-9a-f]{64}", config_hash(a))


def test_code_hash_covers_the_named_sources(tmp_path, monkeypatch):
    h_io = code_hash(["io"])
    assert h_io == code_hash("io") == code_hash(["io", "io"])
    assert code_hash(["io", "scenes"]) == code_hash(["scenes", "io"]) != h_io
    assert re.fullmatch(r"[0-9a-f]{64}", code_hash(["_numba"]))
    with pytest.raises(ValueError, match="nosuchpackage"):
        code_hash(["nosuchpackage"])
    # editing a source file changes the hash: use a throwaway copy of a package tree
    pkg = tmp_path / "grainflow"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "sub" / "__init__.py").write_text("x = 1\n")
    monkeypatch.setattr(grainflow, "__file__", str(pkg / "__init__.py"))
    h1 = code_hash(["sub"])
    (pkg / "sub" / "__init__.py").write_text("x = 2\n")
    assert code_hash(["sub"]) != h1
