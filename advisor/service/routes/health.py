"""``GET /health``: liveness, the loaded model and the advice queue."""
from __future__ import annotations

import time

from fastapi import APIRouter, Request

from ..schemas import HealthResponse
from ..state import service_state

router = APIRouter()


@router.get("/health", response_model=HealthResponse)
async def health(request: Request) -> dict:
    """Answer at once, whatever is computing: the event loop never runs model work."""
    s = service_state(request)
    return {"status": "ok", "model_kind": s.model.kind, "training_rows": int(s.model.n_train_),
            "model_digest": (getattr(s.model, "card_", {}) or {}).get("card_sha256"),
            "uptime_s": round(time.time() - s.started, 1), "advise_in_flight": s.admission.admitted}
