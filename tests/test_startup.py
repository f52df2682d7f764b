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


def test_one_query_imports_neither_sklearn_nor_pandas_nor_numba():
    """A what-if point on the shipped model loads the posterior grid (numpy/scipy only):
    scikit-learn (≈ 1.4 s cold with scipy.stats), pandas (≈ 0.5 s) and numba stay out."""
    code = ("import sys; from advisor.cli import main; "
            "rc = main(['query', '--temperature-K', '450', '--speed-rpm', '27000', '--initial-clearance-mm', "
            "'0.005', '--json']); "
            "print('LOADED=' + ','.join(m for m in ('sklearn', 'pandas', 'numba', 'torch', 'matplotlib', 'cvxpy') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    line = [x for x in out.stdout.splitlines() if x.startswith("LOADED=")]
    assert line and line[0] == "LOADED=", f"query imported: {line[0][7:] if line else out.stdout[-300:]}"
    assert '"vibration_mm_s"' in out.stdout
