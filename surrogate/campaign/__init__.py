"""Experiment campaigns: designs of experiments (:mod:`.design`), runs through the
high-fidelity model in parallel (:mod:`.run`, via :mod:`highfi.runner`: local processes or
Dask) and the Parquet dataset they fill (:mod:`.store`: schema, run ids, atomic writes)."""
from .design import make_design, parse_bounds
from .run import CampaignSummary, run_campaign
from .store import DatasetError, read_dataset

__all__ = ["make_design", "parse_bounds", "run_campaign", "CampaignSummary", "DatasetError", "read_dataset"]
