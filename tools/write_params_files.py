"""Write config/<node>.yaml of every registered estimator and of the player from their specs.

    python tools/write_params_files.py            # (re)write the files
    python tools/write_params_files.py --check    # exit 1 if a shipped file differs

Each parameter is stated once, in its estimator's configuration dataclass (name, default,
unit, range, description) or in the player's ``SPECS``; this writes the documented params
file from it, followed, for an estimator, by the node-only parameters of the generic
estimator node.  ``test/test_params_files.py`` runs the check.

Values are the defaults, with one exception: the player's file gives ``wait_for`` the
graph's consumers (:func:`graph_consumers`: the recorder's and every built-in estimator's
default ``consumer_name``), so a player started from it never loses the first messages,
while the code default stays empty for a player run on its own or by a tool that names its
own consumers (``sampex-att replay``).  :data:`PLAYER_FILE_VALUES` holds that exception.
"""

from __future__ import annotations

import argparse
import sys
import textwrap
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from sampex_att_ros.core.streams.feed import EstimatorSpec  # noqa: E402
from sampex_att_ros.estimators import BUILTIN, load_estimator  # noqa: E402
from sampex_att_ros.nodes.estimator import node_specs  # noqa: E402
from sampex_att_ros.nodes.params import ParamSpec, non_empty  # noqa: E402
from sampex_att_ros.nodes.player import SPECS as PLAYER_SPECS  # noqa: E402
from sampex_att_ros.nodes.recorder import SPECS as RECORDER_SPECS  # noqa: E402

__all__ = ["PLAYER_FILE_VALUES", "graph_consumers", "params_file_text", "player_file_text"]


def _default(specs: tuple[ParamSpec, ...], name: str) -> Any:
    return next(s.default for s in specs if s.name == name)


def graph_consumers() -> list[str]:
    """The consumer names of the graph's nodes: the recorder, then every built-in estimator."""
    return [_default(RECORDER_SPECS, "consumer_name"),
            *(_default(node_specs(name), "consumer_name") for name in BUILTIN)]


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
    return str(value)


def _entry(name: str, value: Any, comment: str) -> list[str]:
    head = f"    {name}: {_yaml(value)}"
    if len(head) > 56:  # a value too long to leave room for the comment: the comment goes below
        return [head] + [f"{'':<34}  # {line}" for line in textwrap.wrap(comment, width=100 - 34 - 4)]
    lines = textwrap.wrap(comment, width=100 - max(len(head), 34) - 4) or [""]
    out = [f"{head:<34}  # {lines[0]}"]
    out += [f"{'':<34}  #   {rest}" for rest in lines[1:]]
    return out


def params_file_text(spec: EstimatorSpec) -> str:
    """The documented params file of estimator ``spec``'s node."""
    first = spec.description.split(". ")[0]
    lines = [f"# {line}" for line in textwrap.wrap(f"Parameters of the {spec.name} node: {first}.", width=96)]
    lines += [
        f"# Generated from {spec.config.__module__}.{spec.config.__name__} by tools/write_params_files.py",
        "# (every parameter is declared once, there).  Degrees only in *_deg, else SI.",
        "# `sampex-att process --params FILE` reads this file too, as the node does: a `/**` section",
        "# applies, this node's section wins; ROS-standard and node-only keys are skipped.",
        "# Keyed /**/<node>: it applies to the node in any namespace (launch namespace:=, -r __ns:=).",
        f"/**/{spec.name}:",
        "  ros__parameters:",
    ]
    for info in spec.config.specs():
        unit = f" [{info.unit}]" if info.unit else ""
        rng = info.constraints()
        lines += _entry(info.name, info.default, f"{info.description}{unit}" + (f"; {rng}" if rng else ""))
    lines.append("    # node-only (nodes/estimator.py)")
    lines += _entry("use_sim_time", True, "the player publishes /clock")
    for p in node_specs(spec.name):
        lines += _entry(p.name, p.default, p.description)
    return "\n".join(lines) + "\n"


def player_file_text() -> str:
    """The documented params file of the player (config/player.yaml)."""
    lines = [
        "# Parameters of the player node (sampex_att_ros.nodes.player): replays a bag onto its recorded",
        "# topics, without loss at any speed.",
        "# Generated from sampex_att_ros.nodes.player.SPECS by tools/write_params_files.py (every",
        "# parameter is declared once, there).",
        "# Use: ros2 run sampex_att_ros player --ros-args --params-file config/player.yaml -p bag:=PATH",
        "# Every value is the default, except: wait_for names the graph's consumers, so the player waits",
        "# for them (startup_timeout_s) and none misses the first messages; running fewer, name those",
        '# (-p "wait_for:=[recorder]"), or none (-p "wait_for:=[]").',
        "# Keyed /**/player: it applies to the node in any namespace (launch namespace:=, -r __ns:=).",
        "/**/player:",
        "  ros__parameters:",
    ]
    for spec in PLAYER_SPECS:
        if spec.check is non_empty and not spec.default:  # no default: the user gives it
            lines += _entry(f"# {spec.name}", "PATH", f"(required) {spec.description}")
            continue
        value = PLAYER_FILE_VALUES.get(spec.name, spec.default)
        lines += _entry(spec.name, value, spec.description)
    return "\n".join(lines) + "\n"


def _files() -> dict[Path, str]:
    files = {REPO / "config" / f"{name}.yaml": params_file_text(load_estimator(name)) for name in BUILTIN}
    files[REPO / "config" / "player.yaml"] = player_file_text()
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
