"""The service's limits and its worker pools: how much a request may ask, how many advice
computations run or wait, and the ASGI middleware that enforces the body size."""
from __future__ import annotations

import threading
from dataclasses import dataclass, field

#: Largest batch accepted by /predict.
MAX_BATCH = 10_000
#: Largest request body (bytes).
MAX_BODY_BYTES = 2_000_000
#: Advice computations at once, and how many more may wait before 429.
ADVISE_CONCURRENCY = 1
ADVISE_QUEUE = 2
#: Retry-After (s) of a 429 from /advise (an advice takes 1–4 s).
ADVISE_RETRY_AFTER_S = 5
#: Longest wait (s) for the next piece of a request body: a client that sends its headers
#: and part of a body, then stalls, gets a 408 and its connection back, instead of holding a
#: connection and a coroutine open for ever (400 such half-open connections stayed open
#: > 70 s before, issue #35). The largest body (MAX_BODY_BYTES) arrives in milliseconds on
#: loopback; 15 s between two pieces is nginx's client_body_timeout order (60 s) for slow
#: links, shortened for a service meant for a workstation or a LAN.
BODY_READ_TIMEOUT_S = 15.0
#: Threads for /predict and /clearance work.
PREDICT_THREADS = 2
#: GIL switch interval of the serving process (s; CPython's default 0.005). Measured with
#: benchmarks/service_load.py (h11 parser): /health p99 during back-to-back 10k batches
#: 61 ms at 0.005 s, 54 ms at 0.001 s; with httptools + uvloop (the service extra) 34 ms.
SWITCH_INTERVAL_S = 0.001


@dataclass
class AdviceAdmission:
    """The bounded /advise queue: at most ``ADVISE_CONCURRENCY`` running plus
    ``ADVISE_QUEUE`` waiting; :meth:`admit` says no beyond that (the handler answers 429)."""

    limit: int = ADVISE_CONCURRENCY + ADVISE_QUEUE
    admitted: int = 0
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    def admit(self) -> bool:
        """Take a place if one is free."""
        with self._lock:
            if self.admitted >= self.limit:
                return False
            self.admitted += 1
            return True

    def release(self) -> None:
        """Give the place back (the computation ended, however)."""
        with self._lock:
            self.admitted -= 1


class BodySizeLimit:
    """ASGI middleware: a request body over ``max_bytes`` is a 413, a malformed
    ``Content-Length`` a 400, both as an ``ErrorBody`` — checked on the header when there is
    one, and counted as the body streams in when there is not (chunked uploads), without
    buffering it here; a body that stalls for ``BODY_READ_TIMEOUT_S`` between two pieces is
    a 408 and the connection is closed."""

    def __init__(self, app, max_bytes: int = MAX_BODY_BYTES, read_timeout_s: float | None = None):
        # None: BODY_READ_TIMEOUT_S as it is when a request comes (a test may shorten it)
        self.app, self.max_bytes, self.read_timeout_s = app, int(max_bytes), read_timeout_s

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        from fastapi import HTTPException   # FastAPI re-raises its own while reading a body

        from .schemas import error_response

        length = dict(scope.get("headers") or []).get(b"content-length")
        if length is not None:
            try:
                too_big = int(length) > self.max_bytes
            except ValueError:
                return await error_response(400, "invalid Content-Length header", "content-length")(scope, receive, send)
            if too_big:
                return await error_response(413, f"request body exceeds {self.max_bytes} bytes")(scope, receive, send)
        seen, complete = 0, False
        timeout_s = BODY_READ_TIMEOUT_S if self.read_timeout_s is None else float(self.read_timeout_s)

        async def counted():
            nonlocal seen, complete
            if complete:   # after the body: a disconnect is waited for as long as it takes
                return await receive()
            import anyio

            try:
                with anyio.fail_after(timeout_s):
                    message = await receive()
            except TimeoutError:   # raised where the body is read: the error handlers answer it
                raise HTTPException(408, f"the request body stalled: no data for {timeout_s:g} s",
                                    headers={"Connection": "close"}) from None
            if message["type"] == "http.request":
                seen += len(message.get("body", b""))
                complete = not message.get("more_body", False)
                if length is None and seen > self.max_bytes:
                    raise HTTPException(413, f"request body exceeds {self.max_bytes} bytes")
            return message

        return await self.app(scope, counted, send)
