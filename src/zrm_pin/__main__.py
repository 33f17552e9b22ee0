"""``python -m zrm_pin`` runs the ``zrm`` command line."""

from .cli import main

raise SystemExit(main())
