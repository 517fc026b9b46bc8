"""``nakawari ui A B [-o PROJECT]``: the correction UI, a web app served on 127.0.0.1."""

from __future__ import annotations

import argparse
import socket
import sys
import threading
import time
import webbrowser

from ._common import Progress

__all__ = ["register"]


def _bind(port: int) -> socket.socket:
    from ..io import InputError

    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind(("127.0.0.1", port))
    except OSError as err:
        sock.close()
        raise InputError(f"--port {port}: cannot listen on 127.0.0.1:{port} ({err.strerror})") from None
    sock.listen(64)
    return sock


def cmd_ui(args: argparse.Namespace) -> int:
    import uvicorn

    from ..io import InputError
    from ..web import create_app, default_project_dir, open_project

    if len(args.keyframes) not in (0, 2):
        raise InputError(f"keyframes: expected A and B (or none with -o to reopen a project), got {len(args.keyframes)} file(s)")
    if not args.keyframes and args.out is None:
        raise InputError("keyframes: give A and B, or -o PROJECT_DIR to reopen a project")
    a, b = args.keyframes if args.keyframes else (None, None)
    out = args.out if args.out is not None else default_project_dir(a, b)
    if not 0 <= args.port <= 65535:
        raise InputError(f"--port: expected 0..65535, got {args.port}")
    say = Progress(args.quiet)

    def warn(message: str) -> None:  # even with --quiet
        print(f"nakawari ui: {message}", file=sys.stderr, flush=True)

    sock = _bind(args.port)  # before any write: a busy port leaves no project folder behind
    try:
        session = open_project(a, b, out, method=args.method, preset=args.preset, say=say, warn=warn)
    except BaseException:
        sock.close()
        raise
    say(f"project folder: {out} (method {session.method}, preset {session.preset})")
    port = sock.getsockname()[1]
    url = f"http://127.0.0.1:{port}/"
    app = create_app(session, out_dir=out)
    server = uvicorn.Server(uvicorn.Config(app, log_level="warning", access_log=False, lifespan="off"))
    print(f"nakawari ui: {url}  (Ctrl-C to stop)", flush=True)

    def open_browser() -> None:
        while not server.started and not server.should_exit:
            time.sleep(0.05)
        if server.started:
            webbrowser.open(url)

    if not args.no_browser:
        threading.Thread(target=open_browser, daemon=True).start()
    try:
        server.run(sockets=[sock])
    except KeyboardInterrupt:
        pass
    finally:
        sock.close()
        session.flush()
    print("nakawari ui: stopped; the project is saved in " + str(out), file=sys.stderr, flush=True)
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``ui`` command."""
    from ..label import PRESETS
    from ..match import DEFAULT_METHOD, METHODS

    p = sub.add_parser(
        "ui",
        help="correct the area matches in the browser and preview the inbetweens",
        description="Serve the correction UI on 127.0.0.1. Every change is saved to the project folder, "
        "which is a `nakawari match` output folder (plus ui_state.json).",
    )
    p.add_argument("keyframes", nargs="*", metavar="KEYFRAME",
                   help="keyframes A and B (omit both to reopen the project given by -o)")
    p.add_argument("-o", "--out", default=None, metavar="PROJECT_DIR",
                   help="project folder (default: <A's folder>/<A stem>__<B stem>.nakawari)")
    p.add_argument("--port", type=int, default=0, help="port on 127.0.0.1 (default: a free one)")
    p.add_argument("--no-browser", action="store_true", help="do not open a browser, just print the URL")
    p.add_argument("--method", choices=METHODS, default=None,
                   help=f"matcher (default: the project's, else {DEFAULT_METHOD})")
    p.add_argument("--preset", choices=sorted(PRESETS), default=None,
                   help="labeling constants (default: the project's, else default)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=cmd_ui)
