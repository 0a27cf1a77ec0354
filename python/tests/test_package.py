"""The package's surface: every exported name exists, documented, and the stubs name only what
the extension module has."""

import ast
import inspect
from pathlib import Path

import twip
from twip import _twip


def test_every_public_name_is_documented():
    for name in twip.__all__:
        obj = getattr(twip, name)
        if isinstance(obj, tuple):
            continue
        assert (obj.__doc__ or "").strip(), name


def test_help_of_simulate_reads_well():
    doc = inspect.getdoc(twip.simulate)
    assert "controller" in doc and "Result" in doc and "--set" in doc
    assert list(inspect.signature(twip.simulate).parameters) == [
        "scenario", "set", "controller", "error_estimate"]


def test_stubs_match_the_module():
    stub = ast.parse((Path(twip.__file__).parent / "_twip.pyi").read_text())
    names = [n.name for n in stub.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))]
    for name in names:
        assert hasattr(_twip, name), name
    for cls in (n for n in stub.body if isinstance(n, ast.ClassDef) and not n.name.startswith("_")):
        if issubclass(getattr(_twip, cls.name), Exception):
            continue
        for item in cls.body:
            if isinstance(item, ast.FunctionDef) and not item.name.startswith("__"):
                assert hasattr(getattr(_twip, cls.name), item.name), f"{cls.name}.{item.name}"
