"""The type stubs (_pgk.pyi) name exactly what the native module has, and mypy's stubtest
finds the signatures the module reports (PyO3's text signatures) in them."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pgk
from pgk import _pgk

STUB = Path(pgk.__file__).with_name("_pgk.pyi")


def stub_names() -> tuple[set[str], set[str]]:
    tree = ast.parse(STUB.read_text())
    top: set[str] = set()
    robot: set[str] = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            top.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            top.add(node.target.id)
        if isinstance(node, ast.ClassDef) and node.name == "Robot":
            robot = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
    return top, robot


def test_the_stubs_name_the_module() -> None:
    top, robot = stub_names()
    public = {n for n in dir(_pgk) if not n.startswith("_")} | {"__version__"}
    assert top == public
    methods = {n for n in dir(_pgk.Robot) if not n.startswith("_")}
    assert robot == methods
    assert (STUB.parent / "py.typed").is_file()


def test_stubtest_finds_the_stubs_true_to_the_module() -> None:
    run = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "pgk._pgk"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert run.returncode == 0, run.stdout + run.stderr
