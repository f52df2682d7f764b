"""Dependencies point one way: highfi ← surrogate ← advisor."""
import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FORBIDDEN = {"highfi": {"surrogate", "advisor"}, "surrogate": {"advisor"}}


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module.split(".")[0])
    return names


@pytest.mark.parametrize("package", sorted(FORBIDDEN))
def test_no_upward_imports(package):
    for path in (ROOT / package).rglob("*.py"):
        bad = _imports(path) & FORBIDDEN[package]
        assert not bad, f"{path.relative_to(ROOT)} imports {bad}"


def test_no_pickle_anywhere():
    for package in ("highfi", "surrogate", "advisor"):
        for path in (ROOT / package).rglob("*.py"):
            assert not ({"pickle", "joblib", "cloudpickle", "dill"} & _imports(path)), path
