"""``python -m sampex_att_ros``: the ``sampex-att`` command (:mod:`.commands.cli`)."""

from .commands.cli import main

raise SystemExit(main())
