"""Every public class, function, method and property of the three packages has a
docstring, and the numpydoc sections it uses are well formed (an ``ast`` walk, #22). The
hashed physics modules are held to it too: the model code version hashes their syntax
trees without docstrings (highfi.version), so documenting them invalidates no data."""
import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SECTIONS = {"Parameters", "Returns", "Yields", "Raises", "Warns", "See Also", "Notes", "References", "Examples",
            "Attributes", "Methods", "Other Parameters"}


def _public(tree):
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)) and not node.name.startswith("_"):
            yield node.name, node
            if isinstance(node, ast.ClassDef):
                for m in node.body:
                    if isinstance(m, (ast.FunctionDef, ast.AsyncFunctionDef)) and not m.name.startswith("_"):
                        yield f"{node.name}.{m.name}", m


def _files():
    for pkg in ("highfi", "surrogate", "advisor"):
        yield from sorted((ROOT / pkg).rglob("*.py"))


@pytest.mark.parametrize("path", list(_files()), ids=lambda p: str(p.relative_to(ROOT)))
def test_public_api_is_documented(path):
    rel = str(path.relative_to(ROOT))
    tree = ast.parse(path.read_text(encoding="utf-8"))
    assert ast.get_docstring(tree), f"{rel} has no module docstring"
    missing = [name for name, node in _public(tree) if not ast.get_docstring(node)]
    assert not missing, f"{rel}: no docstring on {', '.join(missing)}"


@pytest.mark.parametrize("path", list(_files()), ids=lambda p: str(p.relative_to(ROOT)))
def test_numpydoc_sections_are_well_formed(path):
    """A line naming a numpydoc section is followed by an underline of its length, and a
    line underlined so names a known section (e.g. not "Parameters (SI)")."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    nodes = [tree] + [n for n in ast.walk(tree) if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef))]
    bad = []
    for n in nodes:
        doc = ast.get_docstring(n) or ""
        lines = [ln.strip() for ln in doc.splitlines()]
        for a, b in zip(lines, lines[1:]):
            if re.fullmatch(r"-{3,}", b):
                if a not in SECTIONS or len(b) != len(a):
                    bad.append(f"{getattr(n, 'name', 'module')}: {a!r} / {b!r}")
    assert not bad, f"{path.relative_to(ROOT)}: malformed numpydoc sections: {bad}"
