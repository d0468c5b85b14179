"""Entry point for ``fof demo synth`` (wired into the CLI elsewhere)."""

from __future__ import annotations

from pathlib import Path

from ..io import write_kroco
from .synthesis import synthesize


def synth_command(
    skill: str,
    n: int,
    seed: int,
    out: Path,
    *,
    tool: str | None = None,
    environment: str | None = None,
    variant: str | None = None,
) -> None:
    """Synthesise ``n`` teaching demonstrations of ``skill`` and write a KROCO file."""
    from rich.progress import Progress

    with Progress() as progress:
        task = progress.add_task(f"teaching {skill}", total=n)
        demos = synthesize(
            skill,
            n,
            seed,
            tool=tool,
            environment=environment,
            variant=variant,
            progress=lambda k: progress.update(task, completed=k),
        )
    write_kroco(out, demos)
