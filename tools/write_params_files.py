"""Write config/<node>.yaml of every built-in estimator, the player and the recorder from their configs.

    python tools/write_params_files.py            # (re)write the files
    python tools/write_params_files.py --check    # exit 1 if a shipped file differs

Each parameter is stated once, as a field of a configuration dataclass (name, default,
unit, range, description): an estimator's in core, the player's, the recorder's and the
generic estimator node's own in ``sampex_att_ros.params.node_configs``.  This writes each
node's documented params file from them.  ``test/test_params_files.py`` runs the check.

Values are the defaults (an estimator node's ``consumer_name``: its name), with one
exception: the player's file gives ``wait_for`` the graph's consumers
(:func:`graph_consumers`: the recorder's and every built-in estimator's ``consumer_name``),
so a player started from it never loses the first messages, while the code default stays
empty for a player run on its own or by a tool that names its own consumers
(``sampex-att replay``).  :data:`PLAYER_FILE_VALUES` holds that exception.  A required
parameter without a default (the player's ``bag``, the recorder's ``output``) is written
commented out.
"""

from __future__ import annotations

import argparse
import json
import sys
import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml  # type: ignore[import-untyped]

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from sampex_att_ros.core.config_fields import Config  # noqa: E402
from sampex_att_ros.core.streams.feed import EstimatorSpec  # noqa: E402
from sampex_att_ros.io.registry import BUILTIN, load_estimator  # noqa: E402
from sampex_att_ros.params.node_configs import (  # noqa: E402
    EstimatorNodeConfig,
    PlayerConfig,
    RecorderConfig,
    estimator_node_defaults,
)

__all__ = ["PLAYER_FILE_VALUES", "estimator_file_text", "graph_consumers", "node_file_text"]


def graph_consumers() -> list[str]:
    """The consumer names of the graph's nodes: the recorder, then every built-in estimator
    (an estimator node's ``consumer_name`` is its name)."""
    return [RecorderConfig.spec("consumer_name").default,
            *(estimator_node_defaults(n)["consumer_name"] for n in BUILTIN)]


#: Player parameters whose value in config/player.yaml is not the code default.
PLAYER_FILE_VALUES: dict[str, Any] = {"wait_for": graph_consumers()}

def _yaml(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, tuple | list):
        return "[" + ", ".join(_yaml(v) for v in value) + "]"
    if isinstance(value, float):
        text = repr(value)  # YAML 1.1 (PyYAML) reads 3e-08 as a string: write 3.0e-08
        if "e" in text and "." not in text.split("e")[0]:
            text = text.replace("e", ".0e", 1)
        return text
    if isinstance(value, str) and yaml.safe_load(f"[{value}]") != [value]:
        return json.dumps(value)  # "" and words YAML reads otherwise (off, 1.0, null) quoted
    return str(value)


def _entry(name: str, value: Any, comment: str) -> list[str]:
    head = f"    {name}: {_yaml(value)}"
    if len(head) > 56:  # a value too long to leave room for the comment: the comment goes below
        return [head] + [f"{'':<34}  # {line}" for line in textwrap.wrap(comment, width=100 - 34 - 4)]
    lines = textwrap.wrap(comment, width=100 - max(len(head), 34) - 4) or [""]
    out = [f"{head:<34}  # {lines[0]}"]
    out += [f"{'':<34}  #   {rest}" for rest in lines[1:]]
    return out


def _entries(config: type[Config], values: Mapping[str, Any]) -> list[str]:
    """One documented line (or more) per field of ``config``: ``values`` in place of defaults."""
    lines: list[str] = []
    for info in config.specs():
        unit = f" [{info.unit}]" if info.unit else ""
        rules = info.constraints()
        comment = f"{info.description}{unit}" + (f"; {rules}" if rules and not info.required else "")
        value = values.get(info.name, info.default)
        if info.required and not value:  # no default: the user gives it
            lines += _entry(f"# {info.name}", "VALUE", f"(required) {comment}")
            continue
        lines += _entry(info.name, value, comment)
    return lines


def node_file_text(node: str, header: Sequence[str], configs: Sequence[type[Config]],
                   values: Mapping[str, Any] | None = None) -> str:
    """The params file of node ``node``: the ``header`` comment lines, then the section
    ``/**/<node>`` with every field of ``configs``."""
    lines = [f"# {line}" for line in header]
    lines += [f"# Keyed /**/{node}: it applies to the node in any namespace (launch namespace:=, "
              "-r __ns:=).", f"/**/{node}:", "  ros__parameters:"]
    for config in configs:
        lines += _entries(config, values or {})
    return "\n".join(lines) + "\n"


def _generated(config: type[Config]) -> list[str]:
    return [f"Generated from {config.__module__}.{config.__name__} by tools/write_params_files.py",
            "(every parameter is declared once, there)."]


def estimator_file_text(spec: EstimatorSpec) -> str:
    """The documented params file of estimator ``spec``'s node."""
    first = spec.description.split(". ")[0]
    header = [*textwrap.wrap(f"Parameters of the {spec.name} node: {first}.", width=96),
              f"Generated from {spec.config.__module__}.{spec.config.__name__} and",
              f"{EstimatorNodeConfig.__module__}.{EstimatorNodeConfig.__name__} (node-only) by "
              "tools/write_params_files.py",
              "(every parameter is declared once, there).  Degrees only in *_deg, else SI.",
              "`sampex-att process --params FILE` reads this file too, as the node does: a `/**` section",
              "applies, this node's section wins; ROS-standard and node-only keys are skipped."]
    text = node_file_text(spec.name, header, (spec.config,))
    lines = ["    # node-only (nodes/estimator.py)",
             *_entry("use_sim_time", True, "the player publishes /clock"),
             *_entries(EstimatorNodeConfig, estimator_node_defaults(spec.name))]
    return text + "\n".join(lines) + "\n"


def player_file_text() -> str:
    """The documented params file of the player (config/player.yaml)."""
    header = ["Parameters of the player node (sampex_att_ros.nodes.player): replays a bag onto its recorded",
              "topics, without loss at any speed.", *_generated(PlayerConfig),
              "Use: ros2 run sampex_att_ros player --ros-args --params-file config/player.yaml -p bag:=PATH",
              "Every value is the default, except: wait_for names the graph's consumers, so the player waits",
              "for them (startup_timeout_s) and none misses the first messages; running fewer, name those",
              '(-p "wait_for:=[recorder]"), or none (-p "wait_for:=[]").']
    return node_file_text("player", header, (PlayerConfig,), PLAYER_FILE_VALUES)


def recorder_file_text() -> str:
    """The documented params file of the recorder (config/recorder.yaml)."""
    header = ["Parameters of the recorder node (sampex_att_ros.nodes.recorder): writes topics of the graph",
              "to a new bag.", *_generated(RecorderConfig),
              "Use: ros2 run sampex_att_ros recorder --ros-args --params-file config/recorder.yaml "
              "-p output:=NEW_BAG",
              "Every value is the default; the output has none and must be given."]
    return node_file_text("recorder", header, (RecorderConfig,))


def _files() -> dict[Path, str]:
    files = {REPO / "config" / f"{name}.yaml": estimator_file_text(load_estimator(name)) for name in BUILTIN}
    files[REPO / "config" / "player.yaml"] = player_file_text()
    files[REPO / "config" / "recorder.yaml"] = recorder_file_text()
    return files


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="compare instead of writing")
    args = ap.parse_args()
    bad = []
    for path, text in _files().items():
        if args.check:
            if not path.exists() or path.read_text() != text:
                bad.append(str(path))
        else:
            path.write_text(text)
            print(f"wrote {path}")
    if bad:
        print("differs from its configuration (run tools/write_params_files.py): " + ", ".join(bad))
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
