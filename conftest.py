"""The whole session's temporary files under pytest's own base folder (tests/ and the
docstring examples of fjmodel/ alike)."""

import os
import tempfile

import pytest


@pytest.fixture(autouse=True, scope="session")
def _temporary_files_under_pytests_base(tmp_path_factory):
    """tempfile's folder, and that of every process a test starts (TMPDIR), inside the
    session's base folder, which pytest prunes to its last three runs: a folder a library
    leaves behind (FMPy's simulate_fmu when an FMU fails, fmpy.extract, an example's
    default output, a doctest's mkdtemp) goes with it instead of piling up in /tmp."""
    folder = str(tmp_path_factory.mktemp("tmp", numbered=False))
    saved_env, saved = os.environ.get("TMPDIR"), tempfile.tempdir
    os.environ["TMPDIR"], tempfile.tempdir = folder, folder
    yield
    tempfile.tempdir = saved
    if saved_env is None:
        os.environ.pop("TMPDIR", None)
    else:
        os.environ["TMPDIR"] = saved_env
