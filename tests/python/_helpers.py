"""Helpers shared by the Python tests (imported as a plain module: pytest puts
this folder on sys.path)."""

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def tether_bin() -> Path:
    """The `tether` binary: $TETHER_BIN, else target/release or target/debug."""
    env = os.environ.get("TETHER_BIN")
    if env:
        return Path(env)
    for profile in ("release", "debug"):
        p = REPO / "target" / profile / "tether"
        if p.exists():
            return p
    pytest.skip("no tether binary: build it (cargo build -p tether-cli) or set TETHER_BIN")
