"""Fixtures shared by several test modules."""

import shutil

import pytest


@pytest.fixture(scope="session")
def liggghts():
    """The LIGGGHTS 3.8 binary; the test skips, with the reason printed, where it is missing
    (tools/install_test_deps.sh installs it)."""
    exe = shutil.which("liggghts") or shutil.which("lmp_auto")
    if exe is None:
        msg = "liggghts binary not found (apt-get install liggghts, or run tools/install_test_deps.sh)"
        print(f"SKIPPED: {msg}")
        pytest.skip(msg)
    return exe
