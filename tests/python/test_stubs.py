"""The type stubs describe the compiled module exactly: same classes, same public members."""

from __future__ import annotations

import ast
from pathlib import Path

import ressort
from ressort import _ressort

STUB = Path(ressort.__file__).parent / "_ressort.pyi"


def stub_names() -> tuple[set[str], dict[str, set[str]]]:
    tree = ast.parse(STUB.read_text())
    top, members = set(), {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            top.add(node.name)
            members[node.name] = {
                n.name for n in node.body if isinstance(n, ast.FunctionDef) and not n.name.startswith("_")
            }
        elif isinstance(node, ast.FunctionDef):
            top.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            top.add(node.target.id)
    return top, members


def test_stubs_list_every_public_name_of_the_compiled_module_and_nothing_else():
    top, members = stub_names()
    compiled = {n for n in dir(_ressort) if not n.startswith("_")} | {"__version__"}
    assert compiled == top | {"__version__"}
    for cls, names in members.items():
        actual = {n for n in dir(getattr(_ressort, cls)) if not n.startswith("_")}
        assert actual == names, cls
