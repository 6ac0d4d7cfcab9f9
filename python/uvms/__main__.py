"""``python -m uvms``: the ``uvms`` command."""

from .cli import main

raise SystemExit(main())
