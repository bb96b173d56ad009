"""Command line: ``railride SUBCOMMAND ...``; each subcommand is a thin call into the library.

Errors (:mod:`railride.errors`) print one line to stderr and exit with their status (2 for
a user mistake, 3 for a failed controller design, 4 for a solver that did not converge),
never a traceback. Warnings print one line each (``railride: warning: ...``), also from
the worker processes of a study or validation (they inherit the format).
"""

from __future__ import annotations

import argparse
import sys
import warnings
from typing import Sequence

from .. import __version__
from ..errors import RailrideError
from . import (comfort_cmd, eigen_cmd, ninedof_cmd, simulate_cmd, study_cmd, validate_cmd,
               vehicle_cmd)

_COMMANDS = [validate_cmd, vehicle_cmd, ninedof_cmd, simulate_cmd, eigen_cmd, study_cmd,
             comfort_cmd]
try:  # optional subcommands whose modules may be absent in a partial install
    from . import modes_cmd

    _COMMANDS.append(modes_cmd)
except ImportError:  # pragma: no cover
    pass


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with all subcommands."""
    parser = argparse.ArgumentParser(
        prog="railride",
        description="Vertical ride comfort of railway passenger cars: 9-DOF and 3-D models, "
                    "active and semi-active suspensions.")
    parser.add_argument("--version", action="version", version=f"railride {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for module in _COMMANDS:
        module.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``railride`` console script; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    default_format = warnings.formatwarning
    warnings.formatwarning = _one_line
    try:
        return int(args.run(args) or 0)
    except RailrideError as exc:   # input 2, design 3, solver 4 (railride.errors)
        print(f"railride: error: {exc}", file=sys.stderr)
        return exc.exit_status
    except KeyboardInterrupt:
        print("railride: interrupted", file=sys.stderr)
        return 130
    finally:
        warnings.formatwarning = default_format


def _one_line(message, category, filename, lineno, line=None) -> str:
    """A warning as one line, without the source line Python adds."""
    first = (str(message).splitlines() or [""])[0]
    return f"railride: warning: {first}\n"


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
