"""``python -m fof_framework`` runs the ``fof`` command line."""

from .cli import main

main()
