"""Model directories without pickle: safetensors weights + a JSON model card.

Layout::

    MODEL_DIR/model_card.json          schema, kind, targets, parameters, domain, metrics,
                                       training-data hash and size, code version, file hashes
    MODEL_DIR/<target>.safetensors     one per target (GP arrays, or torch state dicts)
    MODEL_DIR/domain.safetensors       training inputs for the domain check

    MODEL_DIR/critical_speeds.json     the critical speeds of each contact regime (highfi.modes)

Loading checks the schema, the SHA-256 of every file and of the card itself
(``card_sha256``: any edit of the card is refused), that the card names exactly the files
in the directory (no missing entry, no stray file) and that every name is a plain file
name inside the directory; it refuses pickle-family files and unknown schema versions.

Promotion (:func:`save_model` onto an existing directory) swaps the two directories in one
``renameat2(RENAME_EXCHANGE)`` on Linux, so at every instant the path holds the old or the
new model, complete; elsewhere it falls back to two renames, and :func:`recover` (run by
every load) puts a stranded old model back.
"""
from __future__ import annotations

import datetime as dt
import hashlib
import json
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from highfi.params import ModelParams, ParameterError
from highfi.version import code_version

MODEL_SCHEMA = "fitadvisor.surrogate"
MODEL_SCHEMA_VERSION = 1
CARD = "model_card.json"
CRITICAL_SPEEDS = "critical_speeds.json"
PICKLE_SUFFIXES = {".pkl", ".pickle", ".joblib", ".pt", ".pth", ".bin"}


class ModelFileError(ParameterError):
    """A model directory is missing, corrupt, tampered with or of an unknown schema."""


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _card_digest(card: dict) -> str:
    """SHA-256 of the card's canonical JSON without its own digest."""
    body = {k: v for k, v in card.items() if k != "card_sha256"}
    return hashlib.sha256(json.dumps(body, sort_keys=True, separators=(",", ":"),
                                     default=_json_default).encode()).hexdigest()


def _umask() -> int:
    m = os.umask(0)
    os.umask(m)
    return m


def _exchange(a: Path, b: Path) -> bool:
    """Atomically swap two directories (Linux renameat2 RENAME_EXCHANGE); False if unsupported."""
    import ctypes
    import ctypes.util

    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    AT_FDCWD, RENAME_EXCHANGE = -100, 2
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    rc = fn(AT_FDCWD, os.fsencode(str(a)), AT_FDCWD, os.fsencode(str(b)), RENAME_EXCHANGE)
    return rc == 0


def recover(model_dir: str | Path) -> None:
    """If a non-atomic promotion was killed between its two renames, put the old model back."""
    d = Path(model_dir)
    if d.exists() or not d.parent.is_dir():
        return
    stranded = sorted(d.parent.glob(f".{d.name}.old-*"))
    for old in stranded:
        if (old / CARD).is_file():
            os.replace(old, d)
            return


def _save_arrays(path: Path, arrays: dict) -> None:
    from safetensors.numpy import save_file

    # float64 unless an array is float32 on purpose (posterior grids)
    save_file({k: np.ascontiguousarray(v if isinstance(v, np.ndarray) and v.dtype == np.float32 else
                                       np.asarray(v, dtype=np.float64)) for k, v in arrays.items()}, str(path))


def _load_arrays(path: Path) -> dict:
    from safetensors.numpy import load_file

    return load_file(str(path))


def save_model(model, out_dir: str | Path, metrics: dict | None = None, extra: dict | None = None) -> Path:
    """Write ``model`` (a fitted :class:`surrogate.model.VibrationSurrogate`) to ``out_dir``
    atomically: everything goes to a temporary sibling folder that then replaces ``out_dir``."""
    out = Path(out_dir)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    try:
        files, estimators = {}, {}
        for target, est in model.estimators_.items():
            name = f"{target}.safetensors"
            if model.kind == "gp":
                arrays, meta = est.state()
                _save_arrays(tmp / name, arrays)
            else:
                from safetensors.torch import save_file

                state, meta = est.state()
                tensors = dict(state["tensors"])
                import torch

                for k, v in state["arrays"].items():
                    tensors[f"__array__.{k}"] = torch.tensor(np.asarray(v, dtype=np.float64))
                save_file(tensors, str(tmp / name))
            estimators[target] = {"file": name, "meta": meta}
        dom = model.domain_
        _save_arrays(tmp / "domain.safetensors", {"lower": dom.lower, "upper": dom.upper, "x_train_scaled": dom.x_train_scaled,
                                                   "max_distance": np.array([dom.max_distance])})
        extra_files = []
        if getattr(model, "critical_speeds_", None):
            (tmp / CRITICAL_SPEEDS).write_text(json.dumps(model.critical_speeds_, indent=1), encoding="utf-8")
            extra_files.append({"file": CRITICAL_SPEEDS})
        for f in list(estimators.values()) + [{"file": "domain.safetensors"}] + extra_files:
            files[f["file"]] = _sha256(tmp / f["file"])
        card = {
            "schema": MODEL_SCHEMA, "schema_version": MODEL_SCHEMA_VERSION, "kind": model.kind,
            "targets": model.targets, "inputs": ["temperature_K", "speed_rpm", "initial_clearance_mm"],
            "extra_inputs": list(getattr(model, "extra_inputs_", [])),
            "random_state": model.random_state, "estimator_params": model.estimator_params,
            "estimators": estimators, "files": files, "domain_bounds": model.domain_bounds(),
            "training": {"rows": int(model.n_train_), "dataset_hash": model.train_hash_,
                         "fit_seconds": round(float(getattr(model, "fit_seconds_", float("nan"))), 2)},
            "selection": getattr(model, "selection_", None), "metrics": metrics or {},
            "params": model.params.to_dict(), "code_version": code_version(),
            "created": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"),
        }
        card.update(extra or {})
        card["card_sha256"] = _card_digest(card)
        (tmp / CARD).write_text(json.dumps(card, indent=2, default=_json_default), encoding="utf-8")
        mask = _umask()
        for f in tmp.iterdir():  # safetensors writes 0600 whatever the umask
            os.chmod(f, 0o666 & ~mask)
        os.chmod(tmp, 0o777 & ~mask)
        for f in tmp.iterdir():
            with open(f, "rb") as fh:
                os.fsync(fh.fileno())
        if out.exists():
            if _exchange(tmp, out):  # out now holds the new model, tmp the old one
                shutil.rmtree(tmp, ignore_errors=True)
            else:  # pragma: no cover - non-Linux fallback; recover() repairs a kill in between
                old = out.parent / f".{out.name}.old-{os.getpid()}"
                os.replace(out, old)
                os.replace(tmp, out)
                shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return out


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o).__name__)


def read_model_card(model_dir: str | Path) -> dict:
    """The model card of a model directory, schema- and integrity-checked."""
    d = Path(model_dir)
    recover(d)
    if not d.is_dir():
        raise ModelFileError(f"model directory not found: {d}")
    path = d / CARD
    if not path.is_file():
        raise ModelFileError(f"{d} is not a fitadvisor model directory (no {CARD})")
    try:
        card = json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ModelFileError(f"{path} is not valid JSON ({exc})") from None
    if not isinstance(card, dict) or card.get("schema") != MODEL_SCHEMA:
        raise ModelFileError(f"{path}: schema {card.get('schema') if isinstance(card, dict) else None!r} is not {MODEL_SCHEMA}")
    if card.get("schema_version") != MODEL_SCHEMA_VERSION:
        raise ModelFileError(f"{path}: schema version {card.get('schema_version')} is not supported "
                             f"(this fitadvisor reads version {MODEL_SCHEMA_VERSION})")
    if card.get("card_sha256") != _card_digest(card):
        raise ModelFileError(f"{path} was edited after it was written (its content does not match card_sha256); "
                             "refusing to load — retrain or restore the model")
    for key in ("files", "estimators", "training", "params", "kind", "targets"):
        if key not in card:
            raise ModelFileError(f"{path} lacks the {key!r} entry; refusing to load")
    return card


def _check_files(d: Path, card: dict) -> None:
    """Names are plain files inside ``d``; the card lists exactly the files present."""
    files = card["files"]
    if not isinstance(files, dict):
        raise ModelFileError(f"{d}: the card's 'files' entry is not a table of hashes")
    named = {info.get("file") for info in card["estimators"].values()} | {"domain.safetensors"}
    for name in set(files) | named:
        if not isinstance(name, str) or Path(name).name != name or name in ("", ".", ".."):
            raise ModelFileError(f"{d}: file name {name!r} in the card is not a plain file name inside the directory")
    missing = named - set(files)
    if missing:
        raise ModelFileError(f"{d}: the card has no hash for {', '.join(sorted(missing))}; refusing to load")
    present = {p.name for p in d.iterdir() if p.name != CARD}
    stray = present - set(files)
    if stray:
        raise ModelFileError(f"{d} holds files the card does not list ({', '.join(sorted(stray))}); refusing to load")


def load_model(model_dir: str | Path):
    """Load a model directory written by :func:`save_model`, verifying every file's hash."""
    from .model import Domain, VibrationSurrogate

    d = Path(model_dir)
    card = read_model_card(d)
    pickled = [p.name for p in d.iterdir() if p.suffix.lower() in PICKLE_SUFFIXES]
    if pickled:
        raise ModelFileError(f"{d} contains pickle-family files ({', '.join(pickled)}); fitadvisor never loads "
                             "pickles — remove them or retrain")
    _check_files(d, card)
    for name, digest in card["files"].items():
        f = d / name
        if not f.is_file():
            raise ModelFileError(f"{d}: weight file {name} is missing")
        if _sha256(f) != digest:
            raise ModelFileError(f"{d}: {name} does not match the hash in the model card (tampered or corrupt); "
                                 "refusing to load")
    try:
        model = VibrationSurrogate(card["kind"], card["targets"], ModelParams.from_dict(card["params"]),
                                   card["random_state"], card.get("estimator_params"))
        model.estimators_ = {}
        model.extra_inputs_ = list(card.get("extra_inputs", []))
        for target, info in card["estimators"].items():
            path = d / info["file"]
            if card["kind"] == "gp":
                from .gp_posterior import GPPosterior

                model.estimators_[target] = GPPosterior.from_state(_load_arrays(path), info["meta"])
            else:
                from safetensors.torch import load_file

                from .ensemble import MLPEnsemble

                tensors = load_file(str(path))
                arrays = {k.split(".", 1)[1]: v.numpy() for k, v in tensors.items() if k.startswith("__array__.")}
                tensors = {k: v for k, v in tensors.items() if not k.startswith("__array__.")}
                model.estimators_[target] = MLPEnsemble.from_state({"arrays": arrays, "tensors": tensors}, info["meta"])
        dom = _load_arrays(d / "domain.safetensors")
        model.domain_ = Domain(dom["lower"], dom["upper"], dom["x_train_scaled"], float(dom["max_distance"][0]))
    except ModelFileError:
        raise
    except Exception as exc:
        raise ModelFileError(f"{d}: cannot rebuild the model ({type(exc).__name__}: {exc})") from None
    if CRITICAL_SPEEDS in card["files"]:
        model.critical_speeds_ = json.loads((d / CRITICAL_SPEEDS).read_text(encoding="utf-8"))
    model.n_train_ = card["training"]["rows"]
    model.train_hash_ = card["training"]["dataset_hash"]
    model.selection_ = card.get("selection")
    model.card_ = card
    return model


def reference_model_dir() -> Path:
    """The shipped reference surrogate's directory (package data ``fitadvisor_data``)."""
    from importlib.resources import files

    return Path(str(files("fitadvisor_data") / "reference_surrogate"))


def reference_dataset_path() -> Path:
    from importlib.resources import files

    return Path(str(files("fitadvisor_data") / "reference_dataset.parquet"))


def holdout_dataset_path() -> Path:
    from importlib.resources import files

    return Path(str(files("fitadvisor_data") / "holdout_dataset.parquet"))


def load_reference():
    """The shipped reference surrogate (trained on the shipped reference dataset)."""
    d = reference_model_dir()
    if not (d / CARD).is_file():
        raise ModelFileError(f"the reference surrogate is missing from the installation ({d}); reinstall fitadvisor")
    return load_model(d)
