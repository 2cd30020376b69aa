"""``sampex-att process``: every estimator of the registry over a bag or MDF directory, without ROS.

    sampex-att process SOURCE --out BAG2 [--params FILE ...] [--set NODE.NAME=VALUE ...]
                       [--estimators NAME,...] [--storage mcap|sqlite3]

Writes BAG2 with every message of SOURCE plus every estimator's outputs (identical to
what the estimator nodes publish on a replay of SOURCE), then prints counts per topic
and each estimator's counters.  ``--params`` takes the nodes' params files (e.g.
config/acs_triad.yaml; each applies to the estimators it has a section for); ``--set``
overrides one configuration field (``--set acs_triad.gating_enabled=false``).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import yaml  # type: ignore[import-untyped]

from ..io.bags import STORAGES

__all__ = ["add_parser", "parse_sets", "run"]


def add_parser(sub: Any) -> argparse.ArgumentParser:
    p: argparse.ArgumentParser = sub.add_parser(
        "process",
        help="run the estimators over a bag or MDF directory without ROS and write a new bag",
        description=__doc__.split("\n\n")[0] if __doc__ else None,
    )
    p.add_argument("bag", metavar="SOURCE", type=Path, help="input bag or MDF set-table directory")
    p.add_argument("--out", metavar="BAG2", type=Path, required=True, help="bag to create (must not exist)")
    p.add_argument("--params", metavar="FILE", type=Path, action="append", default=[],
                   help="ROS params file of estimator nodes, e.g. config/acs_triad.yaml (repeatable; "
                        "unknown keys and wrong types are errors)")
    p.add_argument("--set", metavar="NODE.NAME=VALUE", action="append", default=[],
                   help="override one configuration field, VALUE read as YAML (repeatable)")
    p.add_argument("--estimators", metavar="NAME,...", default=None,
                   help="run only these estimators (default: every registered one)")
    p.add_argument("--storage", choices=sorted(STORAGES), default="mcap", help="bag storage (default mcap)")
    p.set_defaults(run=run)
    return p


def parse_sets(items: list[str]) -> dict[str, dict[str, Any]]:
    """``["node.name=value", ...]`` -> ``{node: {name: value}}`` (ValueError naming the item)."""
    out: dict[str, dict[str, Any]] = {}
    for item in items:
        key, sep, text = item.partition("=")
        node, dot, name = key.partition(".")
        if not sep or not dot or not node or not name:
            raise ValueError(f"--set {item!r}: expected NODE.NAME=VALUE")
        out.setdefault(node, {})[name] = yaml.safe_load(text)
    return out


def run(args: argparse.Namespace) -> int:
    from ..io.registry import load_all, load_estimator
    from ..io.sources import open_source
    from ..pipeline.process import configs_from_params_files, process_bag, refuse_existing

    names = None if args.estimators is None else [n.strip() for n in args.estimators.split(",") if n.strip()]
    specs = load_all() if names is None else [load_estimator(n) for n in names]
    configs = configs_from_params_files(specs, args.params)
    for node, values in parse_sets(args.set).items():
        spec = next((s for s in specs if s.name == node), None)
        if spec is None:
            running = ", ".join(s.name for s in specs)
            raise ValueError(f"--set {node}.*: no estimator {node} (running: {running})")
        base = configs.get(node, spec.config())
        configs[node] = spec.config.from_mapping({**base.as_mapping(), **values}, source=f"--set {node}")
    refuse_existing(args.out)
    t0 = time.perf_counter()
    with open_source(args.bag) as src:
        res = process_bag(src, args.out, configs=configs, estimators=[s.name for s in specs],
                          storage=args.storage)
    elapsed = time.perf_counter() - t0
    for topic, n in sorted(res.counts.items()):
        print(f"{topic:24s} {n}")
    for name, counters in res.counters.items():
        faults = {k: int(v) for k, v in counters.items()
                  if ("dropped" in k or "rejected" in k or "bad" in k) and v}
        shown = ", ".join(f"{k} {int(v) if float(v).is_integer() else round(float(v), 3)}"
                          for k, v in counters.items() if v and k not in faults)
        print(f"{name}: {shown}" + (f"; rejected {faults}" if faults else ""))
    print(f"wrote {args.out} in {elapsed:.2f} s")
    return 0


