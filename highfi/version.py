"""Version strings that datasets and models record so every number can be traced back."""
from __future__ import annotations

import hashlib
from functools import lru_cache
from importlib import metadata
from pathlib import Path


def package_version() -> str:
    """The installed fitadvisor version (``0.0.0+unknown`` when run from an uninstalled tree)."""
    try:
        return metadata.version("fitadvisor")
    except metadata.PackageNotFoundError:  # pragma: no cover
        return "0.0.0+unknown"


#: The modules whose code decides a run's numbers (not I/O, plotting or the CLI).
PHYSICS_MODULES = ("params.py", "thermal.py", "geometry.py", "_kernels.py", "twin.py", "assembly.py",
                   "simulation.py", "metrics.py", "branches.py")


def _code_without_docstrings(source: str) -> str:
    """The module's syntax tree with every docstring removed, as text: what decides the
    numbers, so a docstring or a comment edit does not change the code version."""
    import ast

    tree = ast.parse(source)
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if isinstance(body, list) and body and isinstance(body[0], ast.Expr) \
                and isinstance(body[0].value, ast.Constant) and isinstance(body[0].value.value, str):
            node.body = body[1:] or [ast.Pass()]
    return ast.dump(tree, include_attributes=False)


@lru_cache(maxsize=1)
def model_code_hash() -> str:
    """SHA-256 (first 12 hex digits) of the high-fidelity model's physics modules: changes
    whenever the code that decides a run's numbers changes, so cached runs and dataset rows
    are invalidated (run ids include it). Hashes each module's syntax tree without its
    docstrings (comments are not in the tree), so documentation edits keep the version."""
    h = hashlib.sha256()
    for name in PHYSICS_MODULES:
        path = Path(__file__).parent / name
        h.update(path.name.encode())
        h.update(_code_without_docstrings(path.read_text(encoding="utf-8")).encode())
    return h.hexdigest()[:12]


def code_version() -> str:
    """``<package version>+model.<code hash>``."""
    return f"{package_version()}+model.{model_code_hash()}"
