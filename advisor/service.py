"""What-if HTTP service (FastAPI + pydantic, served by uvicorn): ``fitadvisor serve``.

Endpoints: ``GET /health``, ``GET /model`` (model card), ``POST /predict`` (one point or
``{"points": [...]}`` up to MAX_BATCH), ``POST /clearance`` (δ(T) and stresses),
``POST /advise`` (the same inputs and JSON as ``fitadvisor advise --json``).

Behaviour a client can rely on:

* Every error has the body :class:`ErrorBody` (``{"detail": [{"field", "message",
  "allowed"?}]}``), published in the OpenAPI schema for every status the endpoint can
  return: 422 bad input (the field and the allowed range), 413 too large, 429 ``/advise``
  queue full (with ``Retry-After``), 400 malformed headers. Never a 5xx for client input.
* Numbers are strict: ``true`` or ``"27_000"`` is not a number.
* Computation runs off the event loop (a thread pool per kind of work), so ``/health``
  answers while a 10k-point batch or an advice is being computed; ``/advise`` admits
  ADVISE_CONCURRENCY at a time plus ADVISE_QUEUE waiting, and refuses more with 429.
* The docs at ``/docs`` are served from the installed package (fastapi-offline), with no
  external host. No endpoint touches a path the client chooses.
"""
from __future__ import annotations

import json
import threading
import time
from pathlib import Path
from typing import Annotated, Optional, Union

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, TypeAdapter, ValidationError, model_validator

from highfi.domain import ADVICE_DEFAULTS, MODEL_LIMITS
from highfi.jsonsafe import clean

#: Largest batch accepted by /predict.
MAX_BATCH = 10_000
#: Largest request body (bytes).
MAX_BODY_BYTES = 2_000_000
#: Advice computations at once, and how many more may wait before 429.
ADVISE_CONCURRENCY = 1
ADVISE_QUEUE = 2
#: Retry-After (s) of a 429 from /advise (an advice takes 1–4 s).
ADVISE_RETRY_AFTER_S = 5
#: Threads for /predict and /clearance work.
PREDICT_THREADS = 2
#: GIL switch interval of the serving process (s; CPython's default 0.005). Measured with
#: benchmarks/service_load.py (h11 parser): /health p99 during back-to-back 10k batches
#: 61 ms at 0.005 s, 54 ms at 0.001 s; with httptools + uvloop (the service extra) 34 ms.
SWITCH_INTERVAL_S = 0.001


def _json_number(v):
    """Strict numbers: a JSON number (int or float), never ``true`` or ``"27_000"``."""
    if isinstance(v, (bool, str)) or v is None:
        raise ValueError("must be a JSON number")
    return v


_Num = BeforeValidator(_json_number)


def _num(name: str, **kw):
    r = MODEL_LIMITS[name]
    bounds = {"ge" if r.low_inclusive else "gt": r.low, "le": r.high}
    bounds.update(kw)
    return Annotated[float, Field(allow_inf_nan=False, description=f"{r.description} ({r.unit})", **bounds), _Num]


def _bounded(**kw):
    # Field before the validator: pydantic then publishes the bounds as minimum/maximum
    return Annotated[float, Field(allow_inf_nan=False, **kw), _Num]


Temperature = _num("temperature_K")
Speed = _num("speed_rpm")
Clearance = _num("initial_clearance_mm")
#: Interval confidence: above 0.999999 the normal quantile (4.9σ) says nothing a GP fitted
#: on a few thousand runs can back, and at 1 − 1e-16 it is not even representable.
Confidence = _bounded(gt=0.5, le=0.999999)


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class Point(_Strict):
    temperature_K: Temperature
    speed_rpm: Speed
    initial_clearance_mm: Clearance


class Batch(_Strict):
    points: list[Point]
    confidence: Confidence = 0.95


class PointRequest(Point):
    confidence: Confidence = 0.95


#: The /predict body: one point or a batch. Validated in the worker thread (see
#: ``_predict_raw``), so its schema is published by hand from the same adapter.
PREDICT_BODY = TypeAdapter(Union[Batch, PointRequest])
_PREDICT_SCHEMA = PREDICT_BODY.json_schema(ref_template="#/components/schemas/{model}")
PREDICT_SCHEMA_DEFS = _PREDICT_SCHEMA.pop("$defs", {})
PREDICT_OPENAPI = {"requestBody": {"required": True, "content": {"application/json": {"schema": _PREDICT_SCHEMA}}}}


class ClearanceRequest(_Strict):
    temperature_K: Union[Temperature, list[Temperature]]
    initial_clearance_mm: Optional[Clearance] = None
    ring_temperature_K: Optional[Temperature] = None


class AdviseRequest(_Strict):
    temperature_range_K: tuple[Temperature, Temperature] = ADVICE_DEFAULTS["temperature_range_K"]
    speed_range_rpm: tuple[Speed, Speed] = ADVICE_DEFAULTS["speed_range_rpm"]
    required_speed_rpm: Optional[tuple[Speed, Speed]] = None
    vibration_ratio: Optional[_bounded(ge=1.0, le=1000.0)] = None
    vibration_limit_mm_s: Optional[_bounded(gt=0.0, le=1e4)] = None
    machine_class: Optional[str] = None
    assembly_temperature_K: _bounded(ge=200.0, le=400.0) = ADVICE_DEFAULTS["assembly_temperature_K"]
    confidence: _bounded(ge=0.5, le=0.999) = 0.95
    margin_pct: Optional[_bounded(ge=0.0, le=50.0)] = None

    @model_validator(mode="after")
    def _ordered(self):
        for name in ("temperature_range_K", "speed_range_rpm", "required_speed_rpm"):
            v = getattr(self, name)
            if v is not None and v[0] > v[1]:
                raise ValueError(f"{name}: low ({v[0]:g}) must not exceed high ({v[1]:g})")
        return self


# ------------------------------------------------------------------ success responses
# Every 200 is published with its shape, so a client (or a schema fuzzer) can check it.
class _Open(BaseModel):
    """A response that may carry more keys than the ones listed (extra keys allowed)."""

    model_config = ConfigDict(extra="allow")


class HealthResponse(BaseModel):
    status: str
    model_kind: str
    training_rows: int
    model_digest: Optional[str] = Field(None, description="card_sha256 of the loaded model")
    uptime_s: float
    advise_in_flight: int


class ModelCardResponse(_Open):
    """The model card (``fitadvisor inspect MODEL --json``) without the estimators' state."""

    schema_: str = Field(alias="schema")
    kind: str
    targets: list[str]
    card_sha256: str


class Prediction(_Open):
    """One what-if answer (query keys; more targets may follow)."""

    temperature_K: float
    speed_rpm: float
    initial_clearance_mm: float
    vibration_mm_s: Optional[float]
    lower_mm_s: Optional[float]
    upper_mm_s: Optional[float]
    in_domain: bool
    confidence: Optional[float] = None


class BatchPredictions(BaseModel):
    predictions: list[Prediction]
    confidence: float


class ClearanceRecord(_Open):
    temperature_K: float
    clearance_mm: float
    pedestal_growth_mm: float
    ring_growth_mm: float
    interference: bool


class AdviceResponse(_Open):
    """The advice (``fitadvisor advise --json``): the contract keys; more follow."""

    recommendation: str
    feasible: bool
    initial_clearance_mm: Optional[float]
    speed_window_rpm: Optional[list[Optional[float]]]
    max_temperature_K: Optional[float]
    critical_speeds_rpm: list
    binding_constraints: list[str]
    assembly_temperature_K: float
    iso_fit: Optional[dict]
    clearance_band_mm: Optional[dict]
    temperature_bands: list


#: The /predict 200 body (rendered in the worker thread, so published by hand like its input).
_PREDICT_RESPONSE = TypeAdapter(Union[BatchPredictions, Prediction]).json_schema(
    ref_template="#/components/schemas/{model}", mode="serialization")
PREDICT_RESPONSE_DEFS = _PREDICT_RESPONSE.pop("$defs", {})
PREDICT_RESPONSE_SCHEMA = _PREDICT_RESPONSE


class ErrorItem(BaseModel):
    field: str
    message: str
    allowed: Optional[str] = None


class ErrorBody(BaseModel):
    """The body of every error response."""

    detail: list[ErrorItem]


def _error(status: int, message: str, field: str = "body", headers: dict | None = None):
    from fastapi.responses import JSONResponse

    return JSONResponse({"detail": [{"field": field, "message": message}]}, status_code=status, headers=headers)


def _responses(*codes: int) -> dict:
    text = {400: "malformed request", 413: "request too large", 422: "invalid input (field and allowed range)",
            429: "advice queue full: retry after Retry-After seconds"}
    return {c: {"model": ErrorBody, "description": text[c]} for c in codes}


def create_app(model_dir: str | Path | None = None, expect_digest: str | None = None, allow_ungated: bool = False):
    """The FastAPI app with the surrogate (``model_dir`` or the shipped reference) loaded,
    refused unless its card digest is ``expect_digest`` when given. ``/advise`` refuses
    (422, field ``model``) a surrogate that has not passed its quality gates unless
    ``allow_ungated``.

    Sets the interpreter's GIL switch interval to SWITCH_INTERVAL_S: the batch threads
    hold the GIL for their Python parts (validation, building the rows), and the event
    loop must get it back quickly to answer /health and single points."""
    import sys

    sys.setswitchinterval(SWITCH_INTERVAL_S)
    import anyio
    import numpy as np
    from fastapi import Request
    from fastapi.responses import JSONResponse, Response
    from fastapi.exceptions import RequestValidationError
    from fastapi_offline import FastAPIOffline

    from highfi.params import ParameterError
    from surrogate.persist import load_model_checked

    model = load_model_checked(model_dir, expect_digest)
    model.predict(450.0, 27000.0, 0.005)  # warm the posterior grid (spline coefficients) before the first request
    started = time.time()
    predict_limiter = anyio.CapacityLimiter(PREDICT_THREADS)
    advise_limiter = anyio.CapacityLimiter(ADVISE_CONCURRENCY)
    advise_lock = threading.Lock()
    advise_state = {"admitted": 0}
    # no /redoc: ReDoc's page loads its logo from a CDN; /docs (Swagger UI) is fully offline
    app = FastAPIOffline(title="fitadvisor what-if service", version=getattr(model, "card_", {}).get("code_version", ""),
                         redoc_url=None,
                         description="Predicted outer-ring vibration of a full-ceramic bearing in a steel pedestal, "
                                     "fit clearance δ(T), and design advice. Units are in the field names. Every "
                                     "error body is an ErrorBody.")

    @app.middleware("http")
    async def limit_body(request: Request, call_next):
        length = request.headers.get("content-length")
        if length is not None:
            try:
                too_big = int(length) > MAX_BODY_BYTES
            except ValueError:
                return _error(400, "invalid Content-Length header", "content-length")
            if too_big:
                return _error(413, f"request body exceeds {MAX_BODY_BYTES} bytes")
        elif request.method in ("POST", "PUT", "PATCH"):
            body = b""
            async for chunk in request.stream():
                body += chunk
                if len(body) > MAX_BODY_BYTES:
                    return _error(413, f"request body exceeds {MAX_BODY_BYTES} bytes")
            request._body = body  # starlette re-reads the cached body
        return await call_next(request)

    def _invalid(errors: list, raw: bytes | None = None):
        """The 422 ErrorBody of pydantic errors; for the /predict union (``raw`` given) only
        the errors of the shape the client sent."""
        if raw is not None:
            try:
                sent = json.loads(raw or b"null")
            except (ValueError, RecursionError):   # not JSON, or nested past the parser's depth
                sent = None
            member = "Batch" if isinstance(sent, dict) and "points" in sent else "PointRequest"
            mine = [e for e in errors if member in [str(x) for x in e.get("loc", ())]]
            errors = mine or errors
        out = []
        for e in errors:
            loc = [str(x) for x in e.get("loc", ()) if x not in ("body", "Batch", "PointRequest")
                   and not str(x).startswith(("function-", "union["))]
            ctx = e.get("ctx") or {}
            allowed = ", ".join(f"{k} {v}" for k, v in ctx.items() if k in ("gt", "ge", "lt", "le"))
            out.append({"field": ".".join(loc) or "body", "message": str(e.get("msg", "invalid")),
                        **({"allowed": allowed} if allowed else {})})
        return JSONResponse(clean({"detail": out}), status_code=422)

    @app.exception_handler(RequestValidationError)
    async def validation(request: Request, exc: RequestValidationError):
        return _invalid(list(exc.errors()))

    from starlette.exceptions import HTTPException as StarletteHTTPException

    @app.exception_handler(StarletteHTTPException)
    async def http_error(request: Request, exc: StarletteHTTPException):
        # FastAPI's own 400 (unparsable body), 404, 405 … in the one error shape
        return _error(exc.status_code, str(exc.detail), headers=getattr(exc, "headers", None))

    @app.exception_handler(ParameterError)
    async def parameter_error(request: Request, exc: ParameterError):
        return _error(422, str(exc))

    @app.get("/health", response_model=HealthResponse)
    async def health():
        return {"status": "ok", "model_kind": model.kind, "training_rows": int(model.n_train_),
                "model_digest": (getattr(model, "card_", {}) or {}).get("card_sha256"),
                "uptime_s": round(time.time() - started, 1),
                "advise_in_flight": advise_state["admitted"]}

    @app.get("/model", response_model=ModelCardResponse, response_model_by_alias=True)
    async def card():
        c = dict(getattr(model, "card_", {}))
        c.pop("estimators", None)  # internal state, large
        return clean(c)

    def _predict_batch(body: Batch):
        from pydantic_core import to_json

        q = {k: np.array([getattr(p, k) for p in body.points]) for k in ("temperature_K", "speed_rpm",
                                                                        "initial_clearance_mm")}
        cols = {**q, **model._predict_arrays(q, body.confidence)}
        names = list(cols)
        preds = [dict(zip(names, row)) for row in zip(*(cols[k].tolist() for k in names))]
        # rendered here, in the worker thread, by pydantic-core (Rust; non-finite → null, as
        # clean() does): FastAPI's jsonable_encoder walked the 10k dicts on the event loop
        # (0.35 s per batch, measured) and stalled /health behind back-to-back batches
        return Response(to_json({"predictions": preds, "confidence": body.confidence}, inf_nan_mode="null"),
                        media_type="application/json")

    def _predict_point(body: PointRequest) -> dict:
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return clean(model.predict(body.temperature_K, body.speed_rpm, body.initial_clearance_mm, body.confidence))

    def _predict_raw(raw: bytes):
        """Parse, validate and answer one /predict body — all in the worker thread: for a
        10k-point batch, JSON parsing and validation on the event loop took ≈ 80 ms per
        batch and stalled /health behind back-to-back batches (benchmarks/service_load.py)."""
        try:
            body = PREDICT_BODY.validate_json(raw or b"null")
        except ValidationError as exc:
            return _invalid(list(exc.errors()), raw)
        if isinstance(body, Batch):
            if len(body.points) > MAX_BATCH:
                return _error(413, f"batch of {len(body.points)} points exceeds the limit of {MAX_BATCH}", "points")
            if not body.points:
                return JSONResponse({"predictions": [], "confidence": body.confidence})
            return _predict_batch(body)
        return JSONResponse(_predict_point(body))

    async def predict(request):
        raw = await request.body()
        return await anyio.to_thread.run_sync(_predict_raw, raw, limiter=predict_limiter)

    # the annotation as an object (this module's annotations are strings, and Request is
    # imported locally): FastAPI must see the request, not a body parameter named "request"
    predict.__annotations__ = {"request": Request}
    app.post("/predict", responses={200: {"description": "one prediction, or a batch",
                                          "content": {"application/json": {"schema": PREDICT_RESPONSE_SCHEMA}}},
                                    **_responses(400, 413, 422)}, openapi_extra=PREDICT_OPENAPI)(predict)

    @app.post("/clearance", response_model=list[ClearanceRecord], responses=_responses(400, 413, 422))
    async def clearance(body: ClearanceRequest):
        from highfi.thermal import clearance_table

        temps = body.temperature_K if isinstance(body.temperature_K, list) else [body.temperature_K]
        if len(temps) > MAX_BATCH:
            return _error(413, f"{len(temps)} temperatures exceed the limit of {MAX_BATCH}", "temperature_K")
        if not temps:
            return []
        ring = None if body.ring_temperature_K is None else [body.ring_temperature_K] * len(temps)
        return await anyio.to_thread.run_sync(
            lambda: clean(clearance_table(temps, model.params, body.initial_clearance_mm, ring).to_records()),
            limiter=predict_limiter)

    def _advise(body: AdviseRequest) -> dict:
        from advisor.advise import AdviceRequest, advise as run_advise

        req = AdviceRequest(temperature_range_K=body.temperature_range_K, speed_range_rpm=body.speed_range_rpm,
                            required_speed_rpm=body.required_speed_rpm, vibration_ratio=body.vibration_ratio,
                            vibration_limit_mm_s=body.vibration_limit_mm_s, machine_class=body.machine_class,
                            assembly_temperature_K=body.assembly_temperature_K, confidence=body.confidence,
                            margin_pct=body.margin_pct, allow_ungated=allow_ungated)
        return clean(run_advise(req, model).to_dict())

    @app.post("/advise", response_model=AdviceResponse, responses=_responses(400, 413, 422, 429))
    async def advise(body: AdviseRequest):
        with advise_lock:
            if advise_state["admitted"] >= ADVISE_CONCURRENCY + ADVISE_QUEUE:
                return _error(429, f"{advise_state['admitted']} advice requests in progress or queued; retry later",
                              headers={"Retry-After": str(ADVISE_RETRY_AFTER_S)})
            advise_state["admitted"] += 1
        try:
            return await anyio.to_thread.run_sync(_advise, body, limiter=advise_limiter)
        finally:
            with advise_lock:
                advise_state["admitted"] -= 1

    default_openapi = app.openapi

    def openapi():
        # the /predict body's models are referenced by hand (PREDICT_OPENAPI): publish them
        if app.openapi_schema is None:
            spec = default_openapi()
            known = spec.setdefault("components", {}).setdefault("schemas", {})
            for name, schema in {**PREDICT_SCHEMA_DEFS, **PREDICT_RESPONSE_DEFS}.items():
                known.setdefault(name, schema)
        return app.openapi_schema

    app.openapi = openapi
    return app


def check_port_free(host: str, port: int) -> None:
    """Refuse (one line) a port another process listens on, before uvicorn prints its
    start-up and exits 3."""
    import errno
    import socket

    from highfi.params import ParameterError

    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except socket.gaierror as exc:
        raise ParameterError(f"--host {host!r} is not an address this machine can bind ({exc.strerror})") from None
    family, _, _, _, addr = infos[0]
    with socket.socket(family, socket.SOCK_STREAM) as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)   # as uvicorn binds
        try:
            sock.bind(addr)
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                raise ParameterError(f"port {port} on {host} is already in use: stop the other server or pass "
                                     "--port") from None
            raise ParameterError(f"cannot listen on {host}:{port} ({exc.strerror})") from None


def serve(host: str = "127.0.0.1", port: int = 8000, model_dir: str | Path | None = None,
          expect_digest: str | None = None, allow_ungated: bool = False) -> None:
    """Run the service with uvicorn (loopback unless told otherwise)."""
    import uvicorn

    check_port_free(host, port)
    app = create_app(model_dir, expect_digest, allow_ungated)
    uvicorn.run(app, host=host, port=port, log_level="info")
