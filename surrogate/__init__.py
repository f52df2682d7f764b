"""Designs of experiments, dataset campaigns and surrogates of the high-fidelity model.

    from surrogate import load_reference
    load_reference().predict(temperature_K=450, speed_rpm=27000, initial_clearance_mm=0.005)
"""
from .design import DEFAULT_BOUNDS, FullGrid, LatinHypercube, Sobol, make_design
from .campaign import run_campaign
from .model import ALL_TARGETS, MAIN_TARGET, VibrationSurrogate, fit_surrogate
from .persist import ModelFileError, load_model, load_reference, save_model
from .store import DatasetError, read_dataset

__all__ = ["DEFAULT_BOUNDS", "FullGrid", "LatinHypercube", "Sobol", "make_design", "run_campaign", "ALL_TARGETS",
           "MAIN_TARGET", "VibrationSurrogate", "fit_surrogate", "ModelFileError", "load_model", "load_reference",
           "save_model", "DatasetError", "read_dataset"]
