"""Cold start: ``fitadvisor --help`` imports none of the heavy libraries (measured with
``python -X importtime``: 0.35 s instead of 1.9 s before the lazy imports)."""
import subprocess
import sys

HEAVY = ("numba", "scipy", "torch", "cvxpy", "matplotlib", "fastapi", "sklearn", "pandas", "dask")


def test_help_imports_no_heavy_module():
    code = ("import sys; from advisor.cli import main; rc = main(['--help']); "
            f"print('LOADED=' + ','.join(m for m in {HEAVY!r} if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    line = [x for x in out.stdout.splitlines() if x.startswith("LOADED=")]
    assert line, out.stdout[-500:]
    assert line[0] == "LOADED=", f"--help imported: {line[0][7:]}"
    assert "Commands" in out.stdout  # the help was printed
