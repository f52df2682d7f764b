"""Designs of experiments, dataset campaigns and surrogates of the high-fidelity model.

    from surrogate import load_reference
    load_reference().predict(temperature_K=450, speed_rpm=27000, initial_clearance_mm=0.005)

Names are imported lazily, so that a what-if query does not pay for the design and
campaign machinery (scipy.stats, Dask).
"""
from importlib import import_module

_WHERE = {
    "DEFAULT_BOUNDS": "design", "FullGrid": "design", "LatinHypercube": "design", "Sobol": "design",
    "make_design": "design", "run_campaign": "campaign", "ALL_TARGETS": "model", "MAIN_TARGET": "model",
    "VibrationSurrogate": "model", "fit_surrogate": "model", "ModelFileError": "persist", "load_model": "persist",
    "load_reference": "persist", "save_model": "persist", "DatasetError": "store", "read_dataset": "store",
}
__all__ = sorted(_WHERE)


def __getattr__(name):
    if name in _WHERE:
        return getattr(import_module(f".{_WHERE[name]}", __name__), name)
    raise AttributeError(f"module 'surrogate' has no attribute {name!r}")
