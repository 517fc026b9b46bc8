"""The HTTP layer of the correction UI (Starlette): fixed routes over a :class:`Session`.

Nothing in a request names a file: the keyframes and label maps come from memory, and
``/files/{name}`` serves only names in a fixed list (plus the exports this server wrote),
read through :func:`nakawari.io._ui.read_project_file`. Request bodies are JSON objects
checked key by key; a bad one gets a 4xx ``{"error": "..."}``. See ``docs/ui.md``.
"""

from __future__ import annotations

import hashlib
import json
import os
import threading
from collections.abc import Awaitable, Callable
from importlib import resources
from pathlib import Path
from typing import Any

from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.exceptions import HTTPException
from starlette.middleware import Middleware
from starlette.middleware.trustedhost import TrustedHostMiddleware
from starlette.requests import Request
from starlette.responses import JSONResponse, Response
from starlette.routing import Route

from .. import io as nio
from ..io import _ui as nio_ui
from ._project import export_inbetweens, exported_files
from ._options import MAX_PREVIEW
from ._session import Conflict, Session

__all__ = ["MAX_BODY", "PROJECT_FILES", "create_app"]

#: Largest request body accepted, in bytes.
MAX_BODY = 64 * 1024
#: Project files the page may fetch under ``/files/<name>`` (plus the exports it made).
PROJECT_FILES = ("correspondence.json", "ui_state.json", "labels_a.png", "labels_b.png", "areas.png", "strokes.png")
_STATIC = {
    "app.js": "text/javascript; charset=utf-8",
    "preview.js": "text/javascript; charset=utf-8",
    "app.css": "text/css; charset=utf-8",
}
_NO_STORE = {"Cache-Control": "no-store", "X-Content-Type-Options": "nosniff"}
_CSP = "default-src 'self'; img-src 'self' data: blob:; style-src 'self'; script-src 'self'; frame-ancestors 'none'"


def _error(status: int, message: str, **extra: Any) -> JSONResponse:
    return JSONResponse({"error": message, **extra}, status_code=status, headers=_NO_STORE)


def _json(data: Any) -> JSONResponse:
    return JSONResponse(data, headers=_NO_STORE)


class _BadRequest(Exception):
    def __init__(self, status: int, message: str) -> None:
        super().__init__(message)
        self.status = status


def _is_int(v: object) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


_Field = tuple[Callable[[object], bool], str]


async def _read_body(request: Request, fields: dict[str, _Field], required: tuple[str, ...]) -> dict:
    """The request's JSON object, with only ``fields`` (and ``version``), ``required`` present.

    ``fields`` maps a key to (check, description of what is expected).
    """
    ctype = request.headers.get("content-type", "")
    if ctype.split(";")[0].strip().lower() != "application/json":
        raise _BadRequest(415, f"content-type: expected application/json, got {ctype or 'nothing'!r}")
    declared = request.headers.get("content-length")
    if declared is not None and (not declared.isdigit() or int(declared) > MAX_BODY):
        raise _BadRequest(413, f"body: expected at most {MAX_BODY} bytes, got {declared}")
    chunks, size = [], 0
    async for chunk in request.stream():
        size += len(chunk)
        if size > MAX_BODY:
            raise _BadRequest(413, f"body: expected at most {MAX_BODY} bytes")
        chunks.append(chunk)
    raw = b"".join(chunks)
    try:
        body = json.loads(raw.decode("utf-8")) if raw.strip() else {}
    except (UnicodeDecodeError, json.JSONDecodeError) as err:
        raise _BadRequest(400, f"body: expected a JSON object, got invalid JSON ({err})") from None
    if not isinstance(body, dict):
        raise _BadRequest(400, f"body: expected a JSON object, got {type(body).__name__}")
    allowed = {**fields, "version": (lambda v: _is_int(v) and v >= 0, "the state version (a non-negative int)")}
    for key, value in body.items():
        if key not in allowed:
            raise _BadRequest(400, f"body: unexpected key {key!r}; expected {', '.join(sorted(allowed))}")
        check, what = allowed[key]
        if not check(value):
            raise _BadRequest(400, f"{key}: expected {what}, got {json.dumps(value)[:80]}")
    missing = [k for k in required if k not in body]
    if missing:
        raise _BadRequest(400, f"body: missing {', '.join(repr(k) for k in missing)}")
    return body


def create_app(
    session: Session,
    *,
    out_dir: str | os.PathLike[str],
    allowed_hosts: tuple[str, ...] = ("127.0.0.1", "localhost"),
) -> Starlette:
    """The Starlette application serving one session.

    Parameters
    ----------
    session : Session
        The project state (its ``save`` callback writes ``out_dir``).
    out_dir : path
        The project folder, for ``/files/<name>``.
    allowed_hosts : tuple of str
        Accepted ``Host`` headers (guards against DNS rebinding).
    """
    out = Path(out_dir)
    static = {name: resources.files("nakawari.web").joinpath("static", name).read_bytes() for name in (*_STATIC, "index.html")}
    served = set(PROJECT_FILES) | set(exported_files(out))
    previews: dict[str, list[bytes]] = {}  # token -> PNG of each frame, the last few previews
    cache: dict[str, bytes] = {}
    cache_lock = threading.Lock()

    def cached(key: str, make: Callable[[], bytes]) -> bytes:
        with cache_lock:
            if key not in cache:
                cache[key] = make()
            return cache[key]

    def frame(side: str):
        if side not in ("a", "b"):
            raise HTTPException(404, "not found")
        return session.fa if side == "a" else session.fb

    async def index(request: Request) -> Response:
        return Response(static["index.html"], media_type="text/html; charset=utf-8",
                        headers={**_NO_STORE, "Content-Security-Policy": _CSP})

    async def static_file(request: Request) -> Response:
        name = request.path_params["name"]
        if name not in _STATIC:
            raise HTTPException(404, "not found")
        return Response(static[name], media_type=_STATIC[name], headers=_NO_STORE)

    async def favicon(request: Request) -> Response:
        return Response(status_code=204)

    async def meta(request: Request) -> Response:
        data = await run_in_threadpool(cached, "meta", lambda: json.dumps(session.meta()).encode())
        return Response(data, media_type="application/json", headers=_NO_STORE)

    async def state(request: Request) -> Response:
        return _json(await run_in_threadpool(session.state))

    async def version(request: Request) -> Response:
        return _json({"version": session.version})

    async def image(request: Request) -> Response:
        f = frame(request.path_params["side"])
        data = await run_in_threadpool(cached, f"image_{id(f)}", lambda: nio.encode_png(f.image))
        return Response(data, media_type="image/png", headers=_NO_STORE)

    async def labels(request: Request) -> Response:
        f = frame(request.path_params["side"])
        data = await run_in_threadpool(cached, f"labels_{id(f)}", lambda: f.labeling.labels.astype("<u2").tobytes())
        h, w = f.labeling.labels.shape
        return Response(data, media_type="application/octet-stream",
                        headers={**_NO_STORE, "X-Height": str(h), "X-Width": str(w)})

    async def files(request: Request) -> Response:
        name = request.path_params["name"]
        if name not in served:
            raise HTTPException(404, "not found")
        data = await run_in_threadpool(nio_ui.read_project_file, out, name)
        if data is None:
            raise HTTPException(404, "not found")
        kinds = {".json": "application/json", ".png": "image/png", ".svg": "image/svg+xml",
                 ".gif": "image/gif", ".mp4": "video/mp4"}
        headers = {**_NO_STORE, "Content-Security-Policy": "default-src 'none'; img-src 'self'; media-src 'self'; style-src 'unsafe-inline'"}
        return Response(data, media_type=kinds.get(Path(name).suffix, "application/octet-stream"), headers=headers)

    async def preview_frame(request: Request) -> Response:
        token, k = request.path_params["token"], request.path_params["k"]
        frames = previews.get(token)
        if frames is None or not k.isdigit() or int(k) >= len(frames):
            raise HTTPException(404, "not found")
        return Response(frames[int(k)], media_type="image/png", headers={"Cache-Control": "max-age=600"})

    def make_preview(body: dict) -> dict:
        opts = {k: body[k] for k in ("count", "spacing", "ease", "interp", "unmatched") if k in body}
        result = session.preview(**opts)
        token = hashlib.sha256(json.dumps([result["solve"], opts], sort_keys=True).encode()).hexdigest()[:20]
        if token not in previews:
            pngs = [nio.encode_png(im) for im in result["images"]]
            with cache_lock:
                previews[token] = pngs
                while len(previews) > 4:
                    previews.pop(next(iter(previews)))
        return {"version": result["version"], "solve": result["solve"], "times": result["times"], "token": token,
                "frames": [f"/api/preview/{token}/{k}" for k in range(len(result["times"]))]}

    def export(body: dict) -> dict:
        opts = {k: body[k] for k in ("count", "spacing", "ease", "interp", "unmatched") if k in body}
        names = export_inbetweens(session, out, **opts)
        with cache_lock:
            served.update(names)
        return {"version": session.version, "files": names, "urls": {n: f"/files/{n}" for n in names}}

    def mutation(
        fields: dict[str, _Field],
        required: tuple[str, ...],
        call: Callable[[dict], Any],
        failed: str = "could not save the project, the change was not made",
    ) -> Callable[[Request], Awaitable[Response]]:
        async def endpoint(request: Request) -> Response:
            try:
                body = await _read_body(request, fields, required)
                return _json(await run_in_threadpool(call, body))
            except _BadRequest as err:
                return _error(err.status, str(err))
            except Conflict as err:
                return _error(409, str(err), version=session.version)
            except nio.InputError as err:  # a ValueError too: test it first
                return _error(409, f"{failed}: {err}")
            except ValueError as err:
                return _error(400, str(err))
            except OSError as err:
                return _error(500, f"{failed}: {err}")

        return endpoint

    side_ok: _Field = (lambda v: v in ("a", "b"), '"a" or "b"')
    id_ok: _Field = (_is_int, "an area id (an int)")
    preview_fields: dict[str, _Field] = {
        "count": (lambda v: v is None or (_is_int(v) and 1 <= v <= MAX_PREVIEW), f"an int in 1..{MAX_PREVIEW} or null"),
        "spacing": (lambda v: v is None or (isinstance(v, str) and len(v) <= 400), "a list such as \"0,0.25,0.5,1\" or null"),
        "ease": (lambda v: isinstance(v, str), "an ease name"),
        "interp": (lambda v: isinstance(v, str), "an interpolation name"),
        "unmatched": (lambda v: isinstance(v, str), "fade, hold or hide"),
    }
    pair_fields = {"a": id_ok, "b": id_ok}
    area_fields = {"side": side_ok, "id": id_ok}

    def saved(body: dict) -> dict:
        session.save_now()
        session.flush()
        return {**session.state(), "saved": sorted(n for n in PROJECT_FILES)}

    routes = [
        Route("/", index),
        Route("/static/{name}", static_file),
        Route("/favicon.ico", favicon),
        Route("/api/meta", meta),
        Route("/api/state", state),
        Route("/api/version", version),
        Route("/api/image/{side}", image),
        Route("/api/labels/{side}", labels),
        Route("/files/{name}", files),
        Route("/api/pair", mutation(pair_fields, ("a", "b"),
                                    lambda d: session.pair(d["a"], d["b"], expected=d.get("version"))), methods=["POST"]),
        Route("/api/unpair", mutation(pair_fields, ("a", "b"),
                                      lambda d: session.unpair(d["a"], d["b"], expected=d.get("version"))), methods=["POST"]),
        Route("/api/no_match", mutation(area_fields, ("side", "id"),
                                        lambda d: session.no_match(d["side"], d["id"], expected=d.get("version"))),
              methods=["POST"]),
        Route("/api/clear", mutation(area_fields, ("side", "id"),
                                     lambda d: session.clear(d["side"], d["id"], expected=d.get("version"))),
              methods=["POST"]),
        Route("/api/undo", mutation({}, (), lambda d: session.undo(expected=d.get("version"))), methods=["POST"]),
        Route("/api/redo", mutation({}, (), lambda d: session.redo(expected=d.get("version"))), methods=["POST"]),
        Route("/api/reset", mutation({}, (), lambda d: session.reset(expected=d.get("version"))), methods=["POST"]),
        Route("/api/method", mutation({"method": (lambda v: isinstance(v, str), "a matcher name")}, ("method",),
                                      lambda d: session.set_method(d["method"], expected=d.get("version"))),
              methods=["POST"]),
        Route("/api/view", mutation({"view": (lambda v: isinstance(v, dict), "an object")}, ("view",),
                                    lambda d: session.set_view(d["view"], expected=d.get("version"))),
              methods=["POST"]),
        Route("/api/save", mutation({}, (), saved), methods=["POST"]),
        Route("/api/preview", mutation(preview_fields, (), make_preview), methods=["POST"]),
        Route("/api/preview/{token}/{k}", preview_frame),
        Route("/api/export", mutation(preview_fields, (), export, "export failed"), methods=["POST"]),
    ]

    async def http_error(request: Request, exc: Exception) -> Response:
        status = getattr(exc, "status_code", 500)
        message = {404: "not found", 405: "method not allowed"}.get(status, str(getattr(exc, "detail", exc)))
        return _error(status, message)

    async def server_error(request: Request, exc: Exception) -> Response:
        return _error(500, f"internal error: {type(exc).__name__}: {exc}")

    app = Starlette(
        routes=routes,
        middleware=[Middleware(TrustedHostMiddleware, allowed_hosts=list(allowed_hosts))],
        exception_handlers={HTTPException: http_error, Exception: server_error},
    )
    app.state.session = session
    app.state.served = served
    return app
