"""Synthetic files following interfaces.md, written once per test session."""

import pytest

from grainflow.plots import synthetic

EXPECTED = {"pressures": ["20", "30", "40"], "runs": ["P10V5", "P10V50", "P50V5", "P50V50", "P20F10"]}


@pytest.fixture
def expected():
    """What the synthetic preset asked for (as the workflow passes it)."""
    return dict(EXPECTED)


@pytest.fixture(scope="session")
def synth(tmp_path_factory):
    """Paths of a full synthetic results tree (three pressures, five deep runs)."""
    return synthetic.write_all(tmp_path_factory.mktemp("synth"))


@pytest.fixture(scope="session")
def synth_partial(tmp_path_factory):
    """A preset that ran only P = 20 and one deep run, with no relaxation and no fits."""
    paths = synthetic.write_all(tmp_path_factory.mktemp("partial"), pressures=(20,), runs=("P10V5",), relax=False)
    paths["fits"] = []
    return paths
