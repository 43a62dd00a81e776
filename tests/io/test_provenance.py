"""Provenance helpers: versions, git commit, config and code hashes."""

import re
from pathlib import Path

import pytest

import grainflow
from grainflow.io import code_hash, config_hash, git_commit, versions
from grainflow.io.provenance import CODE_OF, ENGINE_TOOLS, stage_hash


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


def test_engine_tools_count_only_where_named(tmp_path, monkeypatch):
    pkg = tmp_path / "grainflow"
    (pkg / "dem").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "dem" / "__init__.py").write_text("")
    (pkg / "dem" / "kernels.py").write_text("x = 1\n")
    (pkg / "dem" / "cli.py").write_text("y = 1\n")
    monkeypatch.setattr(grainflow, "__file__", str(pkg / "__init__.py"))
    engine, with_cli = code_hash(["dem"]), code_hash(["dem", "dem.cli"])
    (pkg / "dem" / "cli.py").write_text("y = 2\n")  # a tool edit reruns no simulation ...
    assert code_hash(["dem"]) == engine and code_hash(["dem", "dem.cli"]) != with_cli
    (pkg / "dem" / "kernels.py").write_text("x = 2\n")  # ... an engine edit does
    assert code_hash(["dem"]) != engine
    assert "dem.cli" in ENGINE_TOOLS


def _stages_over(path):
    """Stages of CODE_OF whose hash covers the source file ``path`` (relative to grainflow/):
    a named package or module holds it, and an engine tool only where it is named itself."""
    root = Path(grainflow.__file__).resolve().parent
    target = root / path
    module = path.removesuffix(".py").replace("/", ".")
    out = set()
    for stage, names in CODE_OF.items():
        if module in ENGINE_TOOLS and module not in names:
            continue
        for name in names:
            hit = root.joinpath(*name.split("."))
            if (hit.is_dir() and hit in target.parents) or hit.with_suffix(".py") == target:
                out.add(stage)
    return out


def test_stage_hashes_are_meaningful():
    # an engine change reruns every simulation and the study; a report change reruns only the report
    assert {"warm", "simulate", "study"} <= _stages_over("dem/kernels.py")
    assert _stages_over("report/claims.py") == {"report"}
    assert _stages_over("plots/thin.py") == {"plot", "report"}
    assert "simulate" not in _stages_over("dem/cli.py") and "warm" in _stages_over("dem/cli.py")
    # the paper's numbers are judged against by fits, figures and the report, but make no trajectory
    assert _stages_over("paper.py") >= {"fit", "continuum", "plot", "report"}
    assert "simulate" not in _stages_over("paper.py")
    assert stage_hash("simulate") == code_hash(CODE_OF["simulate"])
    with pytest.raises(ValueError, match="stage = 'plots'"):
        stage_hash("plots")


def test_every_writer_records_its_stage_hash():
    """The hash a stage writes into its outputs is the one its rules pass (CODE_OF, one list)."""
    from grainflow.scenes import protocols

    assert protocols.CODE == CODE_OF["simulate"]
    root = Path(grainflow.__file__).resolve().parent
    for path, stage in (("reduce/layout.py", "reduce"), ("fit/driver.py", "fit"),
                        ("fit/continuum_cli.py", "continuum"), ("study/driver.py", "study")):
        assert f'stage_hash("{stage}")' in (root / path).read_text(), path


@pytest.mark.parametrize("stage, packages", [("plot", ("plots",)), ("report", ("report", "plots")),
                                             ("reduce", ("reduce",)), ("fit", ("fit",))])
def test_a_stage_hashes_what_its_modules_import(stage, packages):
    """Every grainflow module that the stage's own modules import at their top is in its hash."""
    import ast

    root = Path(grainflow.__file__).resolve().parent
    for package in packages:
        for path in (root / package).glob("*.py"):
            for node in ast.parse(path.read_text()).body:
                if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("grainflow."):
                    names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
                    module = next(n for n in reversed(names)
                                  if root.joinpath(*n.split(".")[1:]).with_suffix(".py").is_file()
                                  or root.joinpath(*n.split(".")[1:]).is_dir())
                    covered = _stages_over(str(Path(*module.split(".")[1:]).with_suffix(".py")))
                    if root.joinpath(*module.split(".")[1:]).is_dir():
                        covered = _stages_over(str(Path(*module.split(".")[1:]) / "__init__.py"))
                    assert stage in covered, f"{path.name} imports {module}, not in CODE_OF[{stage!r}]"
