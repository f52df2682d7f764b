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

Modules by job: :mod:`.schemas` (bodies, responses, the error body), :mod:`.limits`
(sizes, the advice queue, the body-size middleware), :mod:`.state` (what handlers share),
:mod:`.routes` (one module per endpoint), :mod:`.app` (the app and its server).
"""
from .app import create_app, serve
from .limits import (ADVISE_CONCURRENCY, ADVISE_QUEUE, ADVISE_RETRY_AFTER_S, MAX_BATCH, MAX_BODY_BYTES,
                     PREDICT_THREADS, SWITCH_INTERVAL_S)

__all__ = ["create_app", "serve", "ADVISE_CONCURRENCY", "ADVISE_QUEUE", "ADVISE_RETRY_AFTER_S", "MAX_BATCH",
           "MAX_BODY_BYTES", "PREDICT_THREADS", "SWITCH_INTERVAL_S"]
