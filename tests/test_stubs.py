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


def test_package_type_checks():
    """The package claims to be typed (py.typed): mypy must agree with its annotations."""
    pytest.importorskip("mypy")
    pkg = pathlib.Path(coop.__file__).parent
    r = subprocess.run([sys.executable, "-m", "mypy", "--ignore-missing-imports", "--no-incremental", str(pkg)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
