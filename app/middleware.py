"""Pure ASGI middlewares: the 413 body-size limit, and the last resort that answers unexpected errors.

Both the declared ``Content-Length`` and the bytes actually received are checked (a chunked body has
no length); an accepted body is buffered and replayed to the application.

An exception that escapes the application would reach Starlette's ``ServerErrorMiddleware``, which
answers and then re-raises it; uvicorn then closes the keep-alive connection without
``Connection: close`` and the client's next request on it fails (ECONNRESET).
:class:`UnexpectedErrorMiddleware` answers the 500 problem itself and swallows the exception, so the
connection stays usable.
"""

from __future__ import annotations

import logging

from starlette.types import ASGIApp, Message, Receive, Scope, Send

from app.errors import ApiProblem

__all__ = ["BodySizeLimitMiddleware", "UnexpectedErrorMiddleware", "send_problem"]

logger = logging.getLogger("ffplan.app")


async def send_problem(scope: Scope, send: Send, problem: ApiProblem, *, close: bool = False) -> None:
    """Send ``problem`` as a whole ``application/problem+json`` answer (``close``: and end the connection)."""
    body = problem.to_model(scope.get("path")).model_dump_json(exclude_none=True).encode()
    headers = [(b"content-type", b"application/problem+json"), (b"content-length", str(len(body)).encode())]
    if close:
        headers.append((b"connection", b"close"))
    await send({"type": "http.response.start", "status": problem.status, "headers": headers})
    await send({"type": "http.response.body", "body": body})


class UnexpectedErrorMiddleware:
    """A 500 ``internal_error`` problem for any exception the application lets escape (logged)."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        """Run the application; answer an escaped exception with problem details, keep the connection."""
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        started = False

        async def watch(message: Message) -> None:
            """Pass ``message`` on, noting when the response has started."""
            nonlocal started
            if message["type"] == "http.response.start":
                started = True
            await send(message)

        try:
            await self.app(scope, receive, watch)
        except Exception:
            logger.exception("unhandled error on %s %s", scope.get("method"), scope.get("path"))
            if started:  # nothing sensible can follow a partial answer: let the server close
                raise
            problem = ApiProblem(
                500, "internal_error", "the service failed to answer this request; the failure is logged"
            )
            await send_problem(scope, send, problem)


class BodySizeLimitMiddleware:
    """413 ``payload_too_large`` for bodies over ``max_body_bytes``; everything else passes through."""

    def __init__(self, app: ASGIApp, max_body_bytes: int) -> None:
        self.app = app
        self.max_body_bytes = max_body_bytes
        #: Bytes of an oversized body still read (and dropped) before answering, so clients see the answer.
        self.drain_limit = max(16 * max_body_bytes, 16 * 1024 * 1024)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        """Check the body of an HTTP request, then run the application with it replayed."""
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        declared = None
        for name, value in scope.get("headers", ()):
            if name == b"content-length":
                try:
                    declared = int(value)
                except ValueError:
                    declared = None
        if declared is not None and declared > self.max_body_bytes:
            await self._drain(receive, 0)
            await self._refuse(scope, send, f"the request body declares {declared} bytes")
            return
        chunks: list[bytes] = []
        size = 0
        more = True
        while more:
            message = await receive()
            if message["type"] == "http.disconnect":
                return
            body = message.get("body", b"")
            size += len(body)
            more = bool(message.get("more_body", False))
            if size > self.max_body_bytes:
                if more:
                    await self._drain(receive, size)
                await self._refuse(scope, send, f"the request body has more than {self.max_body_bytes} bytes")
                return
            chunks.append(body)
        replayed = False
        whole = b"".join(chunks)

        async def replay() -> Message:
            """The buffered body once, then the client's next messages (its disconnect)."""
            nonlocal replayed
            if not replayed:
                replayed = True
                return {"type": "http.request", "body": whole, "more_body": False}
            return await receive()

        await self.app(scope, replay, send)

    async def _drain(self, receive: Receive, seen: int) -> None:
        """Read and drop the rest of the body, up to :attr:`drain_limit` bytes."""
        while seen <= self.drain_limit:
            message = await receive()
            if message["type"] != "http.request":
                return
            seen += len(message.get("body", b""))
            if not message.get("more_body", False):
                return

    async def _refuse(self, scope: Scope, send: Send, what: str) -> None:
        problem = ApiProblem(
            413,
            "payload_too_large",
            f"{what}; the limit is {self.max_body_bytes} bytes",
            max_body_bytes=self.max_body_bytes,
        )
        await send_problem(scope, send, problem, close=True)
