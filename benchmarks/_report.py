"""Write a benchmark's results into its own section of docs/benchmarks.md.

Each script owns the text between ``<!-- begin NAME -->`` and ``<!-- end NAME -->`` and
rewrites only that, so scripts can be rerun one at a time. The section starts with the
command that produced it and the machine it ran on.
"""

from __future__ import annotations

import os
import platform
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
REPORT = ROOT / "docs" / "benchmarks.md"
DATA = ROOT.parent / "shared" / "data"

HEADER = """# Benchmarks

Every figure here was produced by a script in `benchmarks/`; each section names the command
that wrote it. Rerun a script to refresh its section. Data under `../shared/data` is read in
place and never copied into the repository.
"""


def machine() -> str:
    """One line describing the machine."""
    return f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"


def revision() -> str:
    """The git commit the figures come from, with "+ uncommitted changes" when dirty."""
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "src"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return head + (" + uncommitted changes in src/" if dirty else "")


def update_section(name: str, title: str, body: str, *, command: str | None = None) -> None:
    """Replace section ``name`` of docs/benchmarks.md with ``body`` (atomic write)."""
    command = command or "python " + " ".join([os.path.relpath(sys.argv[0], ROOT), *sys.argv[1:]])
    block = (
        f"<!-- begin {name} -->\n## {title}\n\n"
        f"Command: `{command}`  \nMachine: {machine()}  \nCode: {revision()}\n\n"
        f"{body.strip()}\n<!-- end {name} -->"
    )
    text = REPORT.read_text(encoding="utf-8") if REPORT.exists() else HEADER
    pattern = re.compile(rf"<!-- begin {re.escape(name)} -->.*?<!-- end {re.escape(name)} -->", re.S)
    text = pattern.sub(lambda _: block, text) if pattern.search(text) else text.rstrip() + "\n\n" + block + "\n"
    REPORT.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=REPORT.parent, suffix=".tmp")
    with os.fdopen(fd, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, REPORT)
