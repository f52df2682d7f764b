"""The house's layers (issue #36): the import contracts of ``pyproject.toml`` hold, a circle
or an upward import breaks them, no import is ignored (the error type and the number
check live in the unhashed ``highfi/validation.py``), ``advise()`` reaches no study, and moving a module keeps the
physics code version."""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("highfi", "surrogate", "advisor")
#: The imports the contracts may ignore: none since ParameterError and check_range moved out
#: of the hashed params.py into highfi/validation.py (issue #36's last edge).
KNOWN_IGNORES: set[str] = set()


def _lint(cwd: Path, env=None) -> subprocess.CompletedProcess:
    exe = Path(sys.executable).with_name("lint-imports")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-c", "from importlinter.cli import lint_imports_command; "
                                                                  "lint_imports_command()"]
    return subprocess.run(cmd + ["--config", str(cwd / "pyproject.toml"), "--no-cache"], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)


def test_the_import_contracts_hold():
    r = _lint(ROOT)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-2000:]
    assert "0 broken" in r.stdout and "5 kept" in r.stdout


def _copy(tmp_path: Path) -> Path:
    for p in PACKAGES:
        shutil.copytree(ROOT / p, tmp_path / p, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    return tmp_path


def _inject(path: Path, line: str) -> None:
    """A lazy import inside a new function: grimp reads it as the contracts must."""
    path.write_text(path.read_text() + f"\n\ndef _injected():\n    {line}\n")


@pytest.mark.parametrize("module, line, broken", [
    # the answer importing a study back: the circle the issue found
    ("advisor/answer/advise.py", "from advisor.studies.compose import advise_with_studies", "advisor: cli"),
    # a check reaching up into the answer (no circle, but against the layers)
    ("advisor/checks/bore.py", "from advisor.answer.request import AdviceRequest", "advisor: cli"),
    # the model reading the article's replication
    ("highfi/model/metrics.py", "from highfi.replication.plan import SPEED_GRID_RPM", "highfi: cli"),
    # a circle inside one sub-package: the findings' plan importing the findings back
    ("highfi/replication/plan.py", "from highfi.replication.findings import FINDINGS", "no import circle"),
    # the physics importing the surrogate
    ("highfi/model/thermal.py", "import surrogate.model", "advisor > surrogate > highfi"),
])
def test_an_upward_import_or_a_circle_breaks_a_contract(tmp_path, module, line, broken):
    root = _copy(tmp_path)
    _inject(root / module, line)
    env = dict(os.environ, PYTHONPATH=str(root))
    r = _lint(root, env)
    assert r.returncode != 0, r.stdout[-2000:]
    # the summary lines "<contract name> KEPT|BROKEN", unwrapped (import-linter folds a long name)
    flat = " ".join(r.stdout.split())
    summary = flat.split(" dependencies.", 1)[-1].split("Contracts:", 1)[0].strip(" -")
    parts = re.split(r"\s*(KEPT|BROKEN)\s*", summary)
    broke = [name for name, status in zip(parts[0::2], parts[1::2]) if status == "BROKEN"]
    assert any(name.startswith(broken) for name in broke), r.stdout[-3000:]


def test_the_contracts_ignore_no_import():
    from importlinter.api import read_configuration

    cfg = read_configuration(str(ROOT / "pyproject.toml"))
    ignored = set()
    for c in cfg["contracts_options"]:
        ignored |= set(c.get("ignore_imports", ()))
    assert ignored == KNOWN_IGNORES


def test_advise_reaches_no_study_and_every_study_is_composed_above_it():
    import grimp

    g = grimp.build_graph(*PACKAGES, cache_dir=None)
    studies = {m for m in g.modules if m.startswith("advisor.studies.")}
    assert {"advisor.studies.sensitivity", "advisor.studies.pedestals", "advisor.studies.verify"} <= studies
    for study in studies:
        assert not g.chain_exists(importer="advisor.answer.advise", imported=study), study
    direct = g.find_modules_directly_imported_by("advisor.studies.compose")
    assert {"advisor.answer.advise", "advisor.studies.sensitivity", "advisor.studies.pedestals",
            "advisor.studies.verify"} <= direct


def test_advise_refuses_a_study_it_does_not_run():
    from highfi.model.params import ParameterError

    from advisor.answer.advise import AdviceRequest, advise

    with pytest.raises(ParameterError, match="advise_with_studies"):
        advise(AdviceRequest(robust=True))


def test_a_move_keeps_the_physics_code_version_and_a_change_does_not():
    """The code hash reads an import as from a sibling: the same module with its imports
    re-pointed to another sub-package hashes the same; a changed number does not."""
    from highfi.version import PHYSICS_MODULES, _code_without_docstrings

    src = (ROOT / "highfi/model/assembly.py").read_text()
    assert "from .geometry import" in src
    moved = src.replace("from .geometry import", "from highfi.somewhere.else_.geometry import") \
               .replace("from .twin import", "from ..model.twin import")
    assert moved != src
    assert _code_without_docstrings(moved) == _code_without_docstrings(src)
    changed = src.replace("from .geometry import", "from .geometry_v2 import")
    assert _code_without_docstrings(changed) != _code_without_docstrings(src)
    p = (ROOT / "highfi/model/params.py").read_text()
    assert "GRAVITY_M_S2 = 9.80665" in p
    assert _code_without_docstrings(p.replace("9.80665", "9.81")) != _code_without_docstrings(p)
    assert all((ROOT / "highfi" / m).is_file() for m in PHYSICS_MODULES)


def test_no_pickle_anywhere():
    """Nothing loaded from disk is unpickled: no module imports a pickling library."""
    import ast

    for package in PACKAGES:
        for path in (ROOT / package).rglob("*.py"):
            tree = ast.parse(path.read_text(encoding="utf-8"))
            names = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
            names |= {n.module.split(".")[0] for n in ast.walk(tree)
                      if isinstance(n, ast.ImportFrom) and n.module and n.level == 0}
            assert not ({"pickle", "joblib", "cloudpickle", "dill"} & names), path
