"""``python -m workbench``: the same as the ``workbench`` command."""

from workbench.core.cli import main

raise SystemExit(main())
