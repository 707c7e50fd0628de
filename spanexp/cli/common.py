"""What every entry point shares: turning our own errors into one clear line, not a traceback."""
from __future__ import annotations

import functools
import sys
from pathlib import Path
from typing import Callable

from ..io import CorruptArtefact
from ..pipeline.specs import ConfigError

# Absolute, so that `python -m spanexp.x`, the console scripts and tests all find it.
CONFIG_PATH = str(Path(__file__).resolve().parents[2] / "conf")
USER_ERRORS = (ConfigError, CorruptArtefact, FileNotFoundError, ValueError, FloatingPointError)


def friendly(name: str) -> Callable:
    """Print `name: error: <message>` and exit 2 for bad input; real bugs keep their traceback."""

    def wrap(fn: Callable) -> Callable:
        @functools.wraps(fn)
        def inner(*args, **kwargs):
            try:
                return fn(*args, **kwargs)
            except USER_ERRORS as err:
                print(f"{name}: error: {err}", file=sys.stderr)
                sys.exit(2)

        return inner

    return wrap
