"""Command line: ``nakawari <command>``.

Every command turns bad input into one line on stderr naming the file and the problem,
exit code 2, no traceback and no partial output. Each command lives in its own private
module ``_cmd_<name>.py`` with a ``register(subparsers)`` function; they are found by name.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys
from collections.abc import Sequence

from .. import __version__
from ._common import EXIT_BAD_INPUT

__all__ = ["main"]

#: Order of the commands in ``--help``; command modules not listed here follow, sorted.
_ORDER = ("match", "inbetween", "ui", "batch", "synth", "eval")


def _command_modules() -> list[str]:
    found = [m.name for m in pkgutil.iter_modules(__path__) if m.name.startswith("_cmd_")]
    rank = {f"_cmd_{n}": k for k, n in enumerate(_ORDER)}
    return sorted(found, key=lambda m: (rank.get(m, len(_ORDER)), m))


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="nakawari",
        description="Stroke correspondence and inbetweening for raster line art.",
    )
    p.add_argument("--version", action="version", version=f"nakawari {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    for name in _command_modules():
        importlib.import_module(f"{__name__}.{name}").register(sub)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``nakawari`` console script."""
    from ..io import InputError

    args = _parser().parse_args(argv)
    try:
        return int(args.func(args))
    except InputError as err:
        print(f"nakawari: error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("nakawari: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
