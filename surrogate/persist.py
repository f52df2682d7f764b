"""Model directories without pickle: safetensors weights + a JSON model card.

Layout::

    MODEL_DIR/model_card.json          schema, kind, targets, parameters, domain, metrics,
                                       training-data hash and size, code version, file hashes
    MODEL_DIR/<target>.safetensors     one per target (GP posterior or ensemble weights, arrays)
    MODEL_DIR/domain.safetensors       training inputs for the domain check

    MODEL_DIR/critical_speeds.json     the critical speeds of each contact regime (highfi.analysis.modes)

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

from highfi.files.io import sha256_file
from highfi.model.params import ModelParams, ParameterError
from highfi.version import code_version

MODEL_SCHEMA = "fitadvisor.surrogate"
MODEL_SCHEMA_VERSION = 1
CARD = "model_card.json"
CRITICAL_SPEEDS = "critical_speeds.json"
PICKLE_SUFFIXES = {".pkl", ".pickle", ".joblib", ".pt", ".pth", ".bin"}
#: The card digest (``card_sha256``) of the shipped reference surrogate, pinned in the code:
#: the card lists the SHA-256 of every file of the directory, so this one value covers every
#: byte of it. :func:`load_reference` refuses a reference directory with any other digest —
#: a card edited and re-digested (tampering), not only a corrupt one. Regenerating the
#: shipped model means updating this value (``fitadvisor inspect data/reference_surrogate``
#: prints it; tests/test_trust.py checks the two agree). Threat model: docs/architecture.md.
REFERENCE_CARD_SHA256 = "b7fceb8f5f1c35681db9014089b2c1a852b6991140b4c7beefe16e8684a457d0"
#: A model card is a few tens of kB (the shipped one: 20 kB); 16 MB is far above any real one.
MAX_CARD_BYTES = 16 * 2 ** 20


class ModelFileError(ParameterError):
    """A model directory is missing, corrupt, tampered with or of an unknown schema."""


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


class ModelOutError(ParameterError):
    """A model output path holds something that is not a model directory fitadvisor wrote."""


def check_model_out(out_dir: str | Path, option: str = "--out") -> Path:
    """Where a model directory may be written without deleting anything the user owns: a
    path that does not exist yet, an empty folder, or a model directory that fitadvisor
    wrote — its card of this schema and nothing but the files the card lists. Anything
    else (a regular file, a link, a folder of other files, a model folder with extra files)
    is refused with one line naming what is there.

    Raises
    ------
    ModelOutError
        ``out_dir`` holds something else.
    """
    from highfi.files.io import OutputPathError, check_writable, file_in_the_way, output_target

    out = Path(out_dir)
    if out.name in ("", ".", "..") or Path(os.path.abspath(out)) == Path.cwd():
        raise ModelOutError(f"{option} {out_dir}: give the model directory a name of its own (not the current folder)")
    try:
        output_target(out)
    except OutputPathError as exc:
        raise ModelOutError(f"{option} {exc}") from None
    blocker = file_in_the_way(out)
    if blocker is not None:
        raise ModelOutError(f"{option} {out}: {blocker} is a file, not a folder")
    try:
        check_writable(out, option)   # a folder nobody may write in: one line before the fit, not after
    except OutputPathError as exc:
        raise ModelOutError(str(exc)) from None
    if not os.path.lexists(out):
        return out
    if out.is_symlink():
        raise ModelOutError(f"{option} {out} is a symbolic link; give the model directory itself (nothing was changed)")
    if not out.is_dir():
        raise ModelOutError(f"{option} {out} is a file, not a model directory: refusing to replace it "
                            "(give a new folder name)")
    present = sorted(p.name for p in out.iterdir())
    if not present:
        return out
    card_path = out / CARD
    try:
        card = json.loads(card_path.read_text(encoding="utf-8")) if card_path.is_file() else None
    except (OSError, ValueError, RecursionError):
        card = None
    if not isinstance(card, dict) or card.get("schema") != MODEL_SCHEMA or not isinstance(card.get("files"), dict):
        shown = ", ".join(present[:3]) + (f" and {len(present) - 3} more" if len(present) > 3 else "")
        raise ModelOutError(f"{option} {out} is a folder that is not a fitadvisor model directory (it holds {shown}): "
                            "refusing to replace it; give a new or empty folder")
    foreign = [n for n in present if n != CARD and n not in card["files"]]
    if foreign or any((out / n).is_dir() for n in present):
        shown = ", ".join(foreign[:3] or [n for n in present if (out / n).is_dir()][:3])
        raise ModelOutError(f"{option} {out} is a model directory that also holds files fitadvisor did not write "
                            f"({shown}): refusing to replace it; move them away or give another folder")
    from highfi.files.io import sha256_file

    # a model of ours that was changed since (its card or a file it lists): the user's now, as a named file is
    changed = ([CARD] if card.get("card_sha256") != _card_digest(card) else []) + sorted(
        n for n, digest in card["files"].items() if (out / n).is_file() and sha256_file(out / n) != digest)
    if changed:
        raise ModelOutError(f"{option} {out} is a model directory whose files were changed since fitadvisor wrote "
                            f"them ({', '.join(changed[:3])}): refusing to replace it; move it away or give "
                            "another folder")
    return out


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
    atomically: everything goes to a temporary sibling folder that then replaces ``out_dir``.

    ``out_dir`` must be new, empty, or a model directory fitadvisor wrote
    (:func:`check_model_out`): nothing the user owns is replaced. Temporaries a killed save
    left beside it are removed first."""
    from highfi.files.io import clean_stale_temporaries, ensure_folder, temp_prefix

    recover(out_dir)  # a promotion killed between its two renames: the old model back first
    out = check_model_out(out_dir, "model directory")
    ensure_folder(out.parent)
    clean_stale_temporaries(out)
    tmp = Path(tempfile.mkdtemp(prefix=temp_prefix(out), dir=out.parent))
    try:
        files, estimators = {}, {}
        for target, est in model.estimators_.items():
            name = f"{target}.safetensors"
            arrays, meta = est.state()   # GP posterior or ensemble weights: plain arrays either way
            _save_arrays(tmp / name, arrays)
            estimators[target] = {"file": name, "meta": meta}
        dom = model.domain_
        _save_arrays(tmp / "domain.safetensors", {"lower": dom.lower, "upper": dom.upper, "x_train_scaled": dom.x_train_scaled,
                                                   "max_distance": np.array([dom.max_distance])})
        extra_files = []
        if getattr(model, "critical_speeds_", None):
            (tmp / CRITICAL_SPEEDS).write_text(json.dumps(model.critical_speeds_, indent=1), encoding="utf-8")
            extra_files.append({"file": CRITICAL_SPEEDS})
        for f in list(estimators.values()) + [{"file": "domain.safetensors"}] + extra_files:
            files[f["file"]] = sha256_file(tmp / f["file"])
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
                _discard_replaced(tmp, out)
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


def _discard_replaced(old: Path, out: Path) -> None:
    """Remove the model directory a promotion swapped out — unless something not of the
    model appeared in it after :func:`check_model_out` looked (a race with the user): then
    it is kept beside ``out`` as ``NAME.replaced-<UTC time>`` and a warning says where."""
    import warnings

    try:
        card = json.loads((old / CARD).read_text(encoding="utf-8"))
        listed = set(card.get("files") or {}) | {CARD}
    except (OSError, ValueError, RecursionError, AttributeError):
        listed = {CARD}
    foreign = [p.name for p in old.iterdir() if p.name not in listed or p.is_dir()]
    if not foreign:
        shutil.rmtree(old, ignore_errors=True)
        return
    keep = out.parent / f"{out.name}.replaced-{dt.datetime.now(dt.timezone.utc):%Y%m%dT%H%M%S}"
    os.replace(old, keep)
    warnings.warn(f"{out} gained files fitadvisor did not write while the model was saved "
                  f"({', '.join(sorted(foreign)[:3])}); the previous directory is kept as {keep}")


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
    if path.stat().st_size > MAX_CARD_BYTES:
        raise ModelFileError(f"{path} is {path.stat().st_size} bytes, larger than any model card "
                             f"({MAX_CARD_BYTES} at most); refusing to load")
    try:
        card = json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ModelFileError(f"{path} is not valid JSON ({str(exc)[:120]})") from None
    except RecursionError:
        raise ModelFileError(f"{path} is nested deeper than any model card; refusing to load") from None
    if not isinstance(card, dict) or card.get("schema") != MODEL_SCHEMA:
        raise ModelFileError(f"{path}: schema {card.get('schema') if isinstance(card, dict) else None!r} is not {MODEL_SCHEMA}")
    if card.get("schema_version") != MODEL_SCHEMA_VERSION:
        raise ModelFileError(f"{path}: schema version {card.get('schema_version')} is not supported "
                             f"(this fitadvisor reads version {MODEL_SCHEMA_VERSION})")
    if card.get("card_sha256") != _card_digest(card):
        raise ModelFileError(f"{path} was edited after it was written (its content does not match card_sha256); "
                             "refusing to load — retrain or restore the model")
    _check_card_structure(card, path)
    return card


def _check_card_structure(card: dict, path: Path) -> None:
    """The card's entries have the types a loader relies on (checked after the digest: a
    card whose digest was recomputed over a wrong structure is refused, not a traceback)."""
    def bad(what: str):
        return ModelFileError(f"{path}: {what}; refusing to load")

    for key in ("files", "estimators", "training", "params", "kind", "targets"):
        if key not in card:
            raise bad(f"the card lacks the {key!r} entry")
    if card["kind"] not in ("gp", "nn"):
        raise bad(f"kind {str(card['kind'])[:40]!r} is neither 'gp' nor 'nn'")
    files, est, targets = card["files"], card["estimators"], card["targets"]
    if not isinstance(files, dict) or not all(isinstance(k, str) and isinstance(v, str) and len(v) == 64
                                              for k, v in files.items()):
        raise bad("'files' is not a table of file names and SHA-256 digests")
    if not isinstance(targets, list) or not targets or not all(isinstance(t, str) for t in targets):
        raise bad("'targets' is not a non-empty list of names")
    if not isinstance(est, dict) or sorted(est) != sorted(targets):
        raise bad("'estimators' does not hold one entry per target")
    for t, info in est.items():
        if not isinstance(info, dict) or not isinstance(info.get("file"), str) or not isinstance(info.get("meta"), dict):
            raise bad(f"the estimator of {t[:40]!r} lacks its file name or its metadata")
    training = card["training"]
    if not isinstance(training, dict) or isinstance(training.get("rows"), bool) \
            or not isinstance(training.get("rows"), int) or training["rows"] < 1 \
            or not isinstance(training.get("dataset_hash"), str):
        raise bad("'training' lacks a positive whole number of rows or the dataset hash")
    if not isinstance(card["params"], dict):
        raise bad("'params' is not a table of parameters")
    for key in ("metrics", "selection"):
        if card.get(key) is not None and not isinstance(card[key], dict):
            raise bad(f"{key!r} is not a table")
    if not isinstance(card.get("extra_inputs", []), list) or not all(isinstance(x, str) for x in card.get("extra_inputs", [])):
        raise bad("'extra_inputs' is not a list of names")
    from highfi.model.domain import MACHINE_INPUTS

    unknown = [x for x in card.get("extra_inputs", []) if x not in MACHINE_INPUTS]
    if unknown:
        raise bad(f"'extra_inputs' names {unknown[0][:40]!r}, not a machine input")
    if isinstance(card.get("random_state", 0), bool) or not isinstance(card.get("random_state", 0), int):
        raise bad("'random_state' is not a whole number")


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
        if sha256_file(f) != digest:
            raise ModelFileError(f"{d}: {name} does not match the hash in the model card (tampered or corrupt); "
                                 "refusing to load")
    try:
        model = VibrationSurrogate(card["kind"], card["targets"], ModelParams.from_dict(card_params(card)),
                                   card["random_state"], card.get("estimator_params"))
        model.estimators_ = {}
        model.extra_inputs_ = list(card.get("extra_inputs", []))
        for target, info in card["estimators"].items():
            path = d / info["file"]
            if card["kind"] == "gp":
                from .gp_posterior import GPPosterior

                model.estimators_[target] = GPPosterior.from_state(_load_arrays(path), info["meta"])
            else:
                from .ensemble_posterior import EnsemblePosterior

                model.estimators_[target] = EnsemblePosterior.from_state(_load_arrays(path), info["meta"])
        dom = _load_arrays(d / "domain.safetensors")
        model.domain_ = Domain(dom["lower"], dom["upper"], dom["x_train_scaled"], float(dom["max_distance"][0]))
        if CRITICAL_SPEEDS in card["files"]:
            model.critical_speeds_ = json.loads((d / CRITICAL_SPEEDS).read_text(encoding="utf-8"))
        model.n_train_ = card["training"]["rows"]
        _probe(model)   # the card's claims (inputs, features, targets) agree with the weights
    except ModelFileError:
        raise
    except Exception as exc:   # a structure the card's checks let through: refused, never a traceback
        raise ModelFileError(f"{d}: cannot rebuild the model ({type(exc).__name__}: {str(exc)[:200]})") from None
    model.n_train_ = card["training"]["rows"]
    model.train_hash_ = card["training"]["dataset_hash"]
    model.selection_ = card.get("selection")
    model.card_ = card
    return model


#: Parameter fields a model card may carry that the model no longer has: the cage geometry
#: (validated but never read, removed in issue #22); dropped when an older card is read.
REMOVED_PARAMETER_FIELDS = {"bearing": ("cage_bore_m", "cage_thickness_m", "cage_width_m")}


def card_params(card: dict) -> dict:
    """The card's parameter set without :data:`REMOVED_PARAMETER_FIELDS`."""
    return {sec: {k: v for k, v in vals.items() if k not in REMOVED_PARAMETER_FIELDS.get(sec, ())}
            if isinstance(vals, dict) else vals for sec, vals in card["params"].items()}


def _probe(model) -> None:
    """One prediction at the middle of the model's domain: a card whose
    inputs or targets do not match its weights (e.g. an edited ``extra_inputs``,
    re-digested) fails here, at load, not at the first query."""
    import warnings

    names = model.domain_inputs()
    if len(names) != model.domain_.lower.size:
        raise ModelFileError(f"cannot rebuild the model: the card names {len(names)} domain inputs, its domain has "
                             f"{model.domain_.lower.size}")
    q = {k: np.array([0.5 * (float(model.domain_.lower[i]) + float(model.domain_.upper[i]))])
         for i, k in enumerate(names)}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = model._predict_arrays(q, 0.95)   # the main target: the features are the same for all
    if not np.isfinite(out["vibration_mm_s"]).all():
        raise ModelFileError("the model predicts a non-finite vibration at the middle of its domain")


def reference_model_dir() -> Path:
    """The shipped reference surrogate's directory (package data ``fitadvisor_data``)."""
    from importlib.resources import files

    return Path(str(files("fitadvisor_data") / "reference_surrogate"))


def reference_dataset_path() -> Path:
    """The shipped reference dataset (package data ``fitadvisor_data``)."""
    from importlib.resources import files

    return Path(str(files("fitadvisor_data") / "reference_dataset.parquet"))


def holdout_dataset_path() -> Path:
    """The shipped hold-out dataset (another design, never trained on)."""
    from importlib.resources import files

    return Path(str(files("fitadvisor_data") / "holdout_dataset.parquet"))


def _expected_digest(expected: str) -> str:
    """``expected`` as 64 lower-case hex digits (a ``sha256:`` prefix allowed), or a
    :class:`ParameterError`."""
    exp = str(expected).strip().lower()
    if exp.startswith("sha256:"):
        exp = exp[len("sha256:"):]
    if len(exp) != 64 or any(c not in "0123456789abcdef" for c in exp):
        raise ParameterError(f"expected digest {str(expected)[:80]!r} is not a SHA-256 (64 hex digits; "
                             "fitadvisor inspect MODEL prints it)")
    return exp


def check_digest(card: dict, expected: str, where: str) -> None:
    """Refuse a model whose card digest is not ``expected`` (a full SHA-256, 64 hex digits)."""
    exp = _expected_digest(expected)
    if card.get("card_sha256") != exp:
        raise ModelFileError(f"{where}: model digest {card.get('card_sha256')} is not the expected {exp}; "
                             "refusing to load (another or a modified model)")


def load_model_checked(model_dir: str | Path | None = None, expect_digest: str | None = None):
    """The model of ``model_dir`` (the shipped reference when None), refused unless its
    card digest is ``expect_digest`` when one is given (its format checked first)."""
    if expect_digest is not None:
        _expected_digest(expect_digest)
    model = load_reference() if model_dir is None else load_model(model_dir)
    if expect_digest is not None:
        check_digest(model.card_, expect_digest, "the shipped reference" if model_dir is None else str(model_dir))
    return model


def load_reference():
    """The shipped reference surrogate (trained on the shipped reference dataset), refused
    unless its card digest is the one pinned in this package (:data:`REFERENCE_CARD_SHA256`)."""
    d = reference_model_dir()
    if not (d / CARD).is_file():
        raise ModelFileError(f"the reference surrogate is missing from the installation ({d}); reinstall fitadvisor")
    model = load_model(d)
    if model.card_.get("card_sha256") != REFERENCE_CARD_SHA256:
        raise ModelFileError(f"the shipped reference surrogate in {d} is not the one this fitadvisor was released "
                             f"with (digest {model.card_.get('card_sha256')}, pinned {REFERENCE_CARD_SHA256}); "
                             "reinstall fitadvisor")
    return model
