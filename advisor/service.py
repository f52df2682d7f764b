"""What-if HTTP service (FastAPI + pydantic, served by uvicorn): ``fitadvisor serve``.

Endpoints: ``GET /health``, ``GET /model`` (model card), ``POST /predict`` (one point or
``{"points": [...]}`` up to MAX_BATCH), ``POST /clearance`` (δ(T) and stresses),
``POST /advise`` (the same inputs and JSON as ``fitadvisor advise --json``). Bad input is a
422 naming the field and the allowed range; bodies over MAX_BODY_BYTES and batches over
MAX_BATCH are refused with 413. No endpoint touches a path the client chooses. The model
is loaded once, when the app is created.
"""
from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated, Optional, Union

from pydantic import BaseModel, ConfigDict, Field, model_validator

from highfi.jsonsafe import clean

#: Largest batch accepted by /predict.
MAX_BATCH = 10_000
#: Largest request body (bytes).
MAX_BODY_BYTES = 2_000_000

Temperature = Annotated[float, Field(ge=20.0, le=1000.0, allow_inf_nan=False, description="K")]
Speed = Annotated[float, Field(gt=0.0, le=100_000.0, allow_inf_nan=False, description="rpm")]
Clearance = Annotated[float, Field(ge=-1.0, le=1.0, allow_inf_nan=False, description="mm")]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class Point(_Strict):
    temperature_K: Temperature
    speed_rpm: Speed
    initial_clearance_mm: Clearance


class Batch(_Strict):
    points: list[Point]
    confidence: Annotated[float, Field(gt=0.5, lt=1.0, allow_inf_nan=False)] = 0.95


class PointRequest(Point):
    confidence: Annotated[float, Field(gt=0.5, lt=1.0, allow_inf_nan=False)] = 0.95


class ClearanceRequest(_Strict):
    temperature_K: Union[Temperature, list[Temperature]]
    initial_clearance_mm: Optional[Clearance] = None
    ring_temperature_K: Optional[Temperature] = None


class AdviseRequest(_Strict):
    temperature_range_K: tuple[Temperature, Temperature] = (100.0, 300.0)
    speed_range_rpm: tuple[Speed, Speed] = (9000.0, 40000.0)
    required_speed_rpm: Optional[tuple[Speed, Speed]] = None
    vibration_limit_mm_s: Optional[Annotated[float, Field(gt=0.0, le=1e4, allow_inf_nan=False)]] = None
    machine_class: str = "group1-flexible"
    confidence: Annotated[float, Field(ge=0.5, le=0.999, allow_inf_nan=False)] = 0.95
    margin_pct: Optional[Annotated[float, Field(ge=0.0, le=50.0, allow_inf_nan=False)]] = None

    @model_validator(mode="after")
    def _ordered(self):
        for name in ("temperature_range_K", "speed_range_rpm", "required_speed_rpm"):
            v = getattr(self, name)
            if v is not None and v[0] > v[1]:
                raise ValueError(f"{name}: low ({v[0]:g}) must not exceed high ({v[1]:g})")
        return self


def create_app(model_dir: str | Path | None = None):
    """The FastAPI app with the surrogate (``model_dir`` or the shipped reference) loaded."""
    import numpy as np
    from fastapi import FastAPI, Request
    from fastapi.exceptions import RequestValidationError
    from fastapi.responses import JSONResponse

    from highfi.params import ParameterError
    from surrogate.persist import load_model, load_reference

    model = load_reference() if model_dir is None else load_model(model_dir)
    model.predict(450.0, 27000.0, 0.005)  # condition the GP now, not on the first request
    started = time.time()
    app = FastAPI(title="fitadvisor what-if service", version=getattr(model, "card_", {}).get("code_version", ""),
                  description="Predicted outer-ring vibration of a full-ceramic bearing in a steel pedestal, "
                              "fit clearance δ(T), and design advice. Units are in the field names.")

    @app.middleware("http")
    async def limit_body(request: Request, call_next):
        length = request.headers.get("content-length")
        if length is not None:
            try:
                too_big = int(length) > MAX_BODY_BYTES
            except ValueError:
                return JSONResponse({"detail": "invalid Content-Length header"}, status_code=400)
            if too_big:
                return JSONResponse({"detail": f"request body exceeds {MAX_BODY_BYTES} bytes"}, status_code=413)
        elif request.method in ("POST", "PUT", "PATCH"):
            body = b""
            async for chunk in request.stream():
                body += chunk
                if len(body) > MAX_BODY_BYTES:
                    return JSONResponse({"detail": f"request body exceeds {MAX_BODY_BYTES} bytes"}, status_code=413)
            request._body = body  # starlette re-reads the cached body
        return await call_next(request)

    @app.exception_handler(RequestValidationError)
    async def validation(request: Request, exc: RequestValidationError):
        errors = []
        for e in exc.errors():
            loc = [str(x) for x in e.get("loc", ()) if x not in ("body",)]
            ctx = e.get("ctx") or {}
            allowed = ", ".join(f"{k} {v}" for k, v in ctx.items() if k in ("gt", "ge", "lt", "le"))
            errors.append({"field": ".".join(loc) or "body", "message": e.get("msg", "invalid"),
                           **({"allowed": allowed} if allowed else {})})
        return JSONResponse({"detail": errors}, status_code=422)

    @app.exception_handler(ParameterError)
    async def parameter_error(request: Request, exc: ParameterError):
        return JSONResponse({"detail": [{"field": "body", "message": str(exc)}]}, status_code=422)

    @app.get("/health")
    def health():
        return {"status": "ok", "model_kind": model.kind, "training_rows": int(model.n_train_),
                "uptime_s": round(time.time() - started, 1)}

    @app.get("/model")
    def card():
        c = dict(getattr(model, "card_", {}))
        c.pop("estimators", None)  # internal state, large
        return clean(c)

    @app.post("/predict")
    async def predict(body: Union[Batch, PointRequest]):  # short CPU work: no thread-pool hop
        if isinstance(body, Batch):
            if len(body.points) > MAX_BATCH:
                return JSONResponse({"detail": f"batch of {len(body.points)} points exceeds the limit of {MAX_BATCH}"},
                                    status_code=413)
            if not body.points:
                return {"predictions": []}
            q = {k: np.array([getattr(p, k) for p in body.points]) for k in ("temperature_K", "speed_rpm",
                                                                            "initial_clearance_mm")}
            res = model._predict_arrays(q, body.confidence)
            preds = [{**{k: float(q[k][i]) for k in q}, **{k: (bool(v[i]) if k == "in_domain" else float(v[i]))
                                                          for k, v in res.items()}} for i in range(len(body.points))]
            return {"predictions": preds, "confidence": body.confidence}
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return model.predict(body.temperature_K, body.speed_rpm, body.initial_clearance_mm, body.confidence)

    @app.post("/clearance")
    def clearance(body: ClearanceRequest):
        from highfi.thermal import clearance_table

        temps = body.temperature_K if isinstance(body.temperature_K, list) else [body.temperature_K]
        if len(temps) > MAX_BATCH:
            return JSONResponse({"detail": f"{len(temps)} temperatures exceed the limit of {MAX_BATCH}"}, status_code=413)
        if not temps:
            return []
        ring = None if body.ring_temperature_K is None else [body.ring_temperature_K] * len(temps)
        return clearance_table(temps, model.params, body.initial_clearance_mm, ring).to_records()

    @app.post("/advise")
    def advise(body: AdviseRequest):
        from advisor.advise import AdviceRequest, advise as run_advise, public

        req = AdviceRequest(temperature_range_K=body.temperature_range_K, speed_range_rpm=body.speed_range_rpm,
                            required_speed_rpm=body.required_speed_rpm, vibration_limit_mm_s=body.vibration_limit_mm_s,
                            machine_class=body.machine_class, confidence=body.confidence, margin_pct=body.margin_pct)
        return clean(public(run_advise(req, model)))

    return app


def serve(host: str = "127.0.0.1", port: int = 8000, model_dir: str | Path | None = None) -> None:
    """Run the service with uvicorn (loopback unless told otherwise)."""
    import uvicorn

    uvicorn.run(create_app(model_dir), host=host, port=port, log_level="info")
