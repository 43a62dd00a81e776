"""Fixture: a private copy of the workflow in a temporary directory."""

import pytest
from workflow_helpers import copy_workflow


@pytest.fixture
def workflow_copy(tmp_path):
    return copy_workflow(tmp_path)
