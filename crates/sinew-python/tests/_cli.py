"""Runs the `sinew` command-line tool (crate `sinew-cli`) for the tests that compare the
Python package with it.

The binary is built once per test session with ``cargo build --release -p sinew-cli`` (what
``cargo run -q --release -p sinew-cli -- ARGS`` does before running it) and then run directly,
so that every comparison does not wait for cargo's build lock. ``SINEW_CLI`` may name a
binary to use instead. Without cargo on PATH (and no ``SINEW_CLI``) the comparisons are
skipped with a message saying so."""

from __future__ import annotations

import functools
import json
import os
import shutil
import subprocess
from pathlib import Path
from typing import Optional, Sequence, Union

import pytest

#: The repository root (this file is crates/sinew-python/tests/_cli.py).
ROOT = Path(__file__).resolve().parents[3]

SKIP_NO_CARGO = (
    "cargo is not on PATH (and SINEW_CLI is not set): the comparison with the `sinew` "
    "command-line tool is skipped"
)


@functools.lru_cache(maxsize=None)
def _binary() -> Optional[str]:
    override = os.environ.get("SINEW_CLI")
    if override:
        return override
    if shutil.which("cargo") is None:
        return None
    build = subprocess.run(
        ["cargo", "build", "--release", "-p", "sinew-cli", "--message-format=json-render-diagnostics"],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        timeout=1800,
    )
    if build.returncode != 0:
        raise RuntimeError(f"cargo build -p sinew-cli failed:\n{build.stderr[-4000:]}")
    executable = None
    for line in build.stdout.splitlines():
        try:
            msg = json.loads(line)
        except ValueError:
            continue
        if (
            msg.get("reason") == "compiler-artifact"
            and msg.get("executable")
            and msg.get("target", {}).get("name") == "sinew"
        ):
            executable = msg["executable"]
    if executable is None:
        raise RuntimeError("cargo build -p sinew-cli reported no `sinew` executable")
    return executable


def cli_available() -> bool:
    return bool(os.environ.get("SINEW_CLI")) or shutil.which("cargo") is not None


def run_cli(
    args: Sequence[Union[str, os.PathLike]],
    cwd: Union[None, str, os.PathLike] = None,
    timeout: float = 300,
) -> subprocess.CompletedProcess:
    """Runs ``sinew ARGS`` (stdout and stderr captured as text); skips the test without cargo."""
    exe = _binary()
    if exe is None:
        pytest.skip(SKIP_NO_CARGO)
    return subprocess.run(
        [exe, *map(os.fspath, args)],
        cwd=ROOT if cwd is None else cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        timeout=timeout,
    )
