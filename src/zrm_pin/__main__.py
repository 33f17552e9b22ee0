"""``python -m zrm_pin`` runs the ``zrm`` command line (signals and start-up as :func:`zrm_pin.cli.main` says)."""

from .cli import main

raise SystemExit(main())
