"""Subcommands of ``sampex-att``: each module has ``add_parser`` and ``run``."""
