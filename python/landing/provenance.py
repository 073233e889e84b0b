"""Which code on which machine measured a result: the stamp on every results page."""
from __future__ import annotations

import functools
import hashlib
import os
import platform
import subprocess
from pathlib import Path

import casadi as ca

from landing import paths


def machine() -> dict:
    """The CPU, its cores, and the Python and CasADi that ran."""
    cpuinfo = Path("/proc/cpuinfo")
    lines = cpuinfo.read_text().splitlines() if cpuinfo.exists() else []
    cpu = next((line.split(":", 1)[1].strip() for line in lines if line.startswith("model name")),
               platform.processor() or platform.machine())
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(), "casadi": ca.__version__}


def commit() -> str:
    """The repository's commit, marked when tracked files have uncommitted changes."""
    def git(*args):
        return subprocess.run(["git", *args], cwd=paths.REPO_ROOT, capture_output=True, text=True).stdout.strip()

    head = git("rev-parse", "--short", "HEAD") or "unknown"
    return head + (" with uncommitted changes" if git("status", "--porcelain", "--untracked-files=no") else "")


def stamp(command: str) -> str:
    """One line for a results page measured by `command`."""
    m = machine()
    return f"Measured by `{command}` at commit {commit()}, on {m['cores']} x {m['cpu']}."


@functools.cache
def code_fingerprint() -> str:
    """A hash of the sources a run depends on, so that a code change never reuses an old run."""
    digest = hashlib.sha256()
    for folder in ("python/landing", "cpp", "lcmtypes"):
        for path in sorted((paths.REPO_ROOT / folder).rglob("*")):
            if path.is_file() and "__pycache__" not in path.parts:
                digest.update(str(path.relative_to(paths.REPO_ROOT)).encode() + path.read_bytes())
    return digest.hexdigest()
