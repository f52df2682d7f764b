"""The docs/ scripts write through the project's output protocol (issue #35.6): a user's file
at one of their names, in the folder given as --out, is refused before any work with one
line and exit 2, and left byte for byte."""
import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _script(name):
    spec = importlib.util.spec_from_file_location(f"docs_{name}", ROOT / "docs" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("name,mine", [("branches", "summary.json"), ("branches", "multivalued.png"),
                                       ("learning_curve", "summary.json"), ("pedestal_materials", "summary.json"),
                                       ("ring_riding", "summary.json")])
def test_a_users_file_in_a_docs_scripts_folder_is_kept(tmp_path, capsys, monkeypatch, name, mine):
    mod = _script(name)
    for heavy in ("runup_check", "score", "pairs", "verified", "study"):   # the work must not start
        if hasattr(mod, heavy):
            monkeypatch.setattr(mod, heavy, lambda *a, **k: pytest.fail("the work started before the refusal"))
    out = tmp_path / "out"
    out.mkdir()
    (out / mine).write_bytes(b"my own notes")
    assert mod.main(["--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not a file fitadvisor wrote" in err[0], err
    assert (out / mine).read_bytes() == b"my own notes"


def test_svgp_without_gpytorch_says_so_in_one_line(capsys, monkeypatch):
    import builtins

    real = builtins.__import__

    def no_gpytorch(name, *a, **k):
        if name == "gpytorch":
            raise ImportError("No module named 'gpytorch'")
        return real(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", no_gpytorch)
    assert _script("svgp_comparison").main([]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "GPyTorch" in err[0]
