"""The .pyi stubs of the native module agree with it (mypy's stubtest), and py.typed ships."""

import pathlib
import subprocess
import sys

import pytest

import coop


def test_py_typed_ships():
    assert (pathlib.Path(coop.__file__).parent / "py.typed").exists()


def test_stubtest_native_module():
    pytest.importorskip("mypy")
    r = subprocess.run([sys.executable, "-m", "mypy.stubtest", "coop._coop"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def test_package_type_checks(tmp_path):
    """The package claims to be typed (py.typed): mypy must agree with its annotations."""
    pytest.importorskip("mypy")
    # Package mode checks the installed coop as a user's mypy would see it (a path inside
    # site-packages would make mypy treat site-packages itself as a source root).
    r = subprocess.run([sys.executable, "-m", "mypy", "--ignore-missing-imports", "--no-incremental", "-p", "coop"],
                       capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
