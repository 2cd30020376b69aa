"""Write config/<node>.yaml of every registered estimator from its configuration fields.

    python tools/write_params_files.py            # (re)write the files
    python tools/write_params_files.py --check    # exit 1 if a shipped file differs

Each parameter is stated once, in its estimator's configuration dataclass (name, default,
unit, range, description); this writes the documented params file from it, followed by
the node-only parameters of the generic estimator node.  ``test/test_params_files.py``
runs the check.
"""

from __future__ import annotations

import argparse
import sys
import textwrap
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from sampex_att_ros.core.streams.estimator import EstimatorSpec  # noqa: E402
from sampex_att_ros.estimators import BUILTIN, load_estimator  # noqa: E402
from sampex_att_ros.nodes.estimator import node_specs  # noqa: E402

__all__ = ["params_file_text"]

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
        f"{spec.name}:",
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


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="compare instead of writing")
    args = ap.parse_args()
    bad = []
    for name in BUILTIN:
        path = REPO / "config" / f"{name}.yaml"
        text = params_file_text(load_estimator(name))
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
