"""``fof learn``: tasks learned from several demonstrations (thesis ch. 6–7).

The commands live next to their methods (:mod:`.exploration.cli`, :mod:`.solutions.cli`)
and register themselves on :data:`learn_app` when imported below.
"""

from __future__ import annotations

import typer
from rich.console import Console
from rich.markup import escape

err = Console(stderr=True)
out = Console()

learn_app = typer.Typer(
    help="Learn tasks from several demonstrations (thesis ch. 6–7).", no_args_is_help=True
)

EXIT_INVALID, EXIT_MALFORMED = 1, 2


def fail(message: str, code: int) -> typer.Exit:
    """Print ``error: message`` on stderr; the exit to raise."""
    err.print(f"[red]error[/]: {escape(message)}")
    return typer.Exit(code)


from .exploration import cli as _exploration_cli  # noqa: E402, F401  (registers its commands)
from .solutions import cli as _solutions_cli  # noqa: E402, F401
