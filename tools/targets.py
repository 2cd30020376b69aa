"""The benches' targets against their last results: docs/results.md and the missed ones.

Reads the targets declared in bench/targets.py and the figures in bench/results/*.json
(what each bench wrote on its last run; nothing is re-run here).

    python tools/targets.py            # write docs/results.md (also: --write)
    python tools/targets.py --check    # exit 1 if docs/results.md differs from bench/results
    python tools/targets.py --missed   # one line per missed target; nothing when all pass

A target whose figure is missing from its bench's JSON is "not measured" and marked miss:
a target is met only when a bench has shown it.
"""

from __future__ import annotations

import argparse
import ast
import importlib.util
import json
import math
import re
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

REPO = Path(__file__).resolve().parents[1]
RESULTS = REPO / "bench" / "results"
DOC = REPO / "docs" / "results.md"


def _declarations() -> ModuleType:
    """bench/targets.py (loaded by path: bench/ is a directory of scripts, not a package)."""
    spec = importlib.util.spec_from_file_location("bench_targets", REPO / "bench" / "targets.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up while building
    spec.loader.exec_module(module)
    return module


decl = _declarations()
Target = decl.Target
Ref = decl.Ref
TARGETS: dict[str, Any] = decl.TARGETS

PASS, MISS = "pass", "miss"
NOT_MEASURED = "not measured"
_STEP = re.compile(r"([^\[\]]*)((?:\[[^\[\]]*\])*)$")
_COND = re.compile(r"\[([^=\[\]]+)=([^\[\]]*)\]")
_SLOT = re.compile(r"\{([^{}]*)\}|\*")


# ------------------------------------------------------------------ figure paths


def _split(path: str) -> list[str]:
    """``path`` split at the dots outside brackets."""
    steps, depth, cur = [], 0, ""
    for ch in path:
        if ch == "." and depth == 0:
            steps.append(cur)
            cur = ""
            continue
        depth += (ch == "[") - (ch == "]")
        cur += ch
    steps.append(cur)
    return steps


def _regex(pattern: str, fill: list[str]) -> re.Pattern[str]:
    """A pattern of bench/targets.py as a regex: ``*`` any text, ``{}`` / ``{a|b}`` a
    capture, or the next text of ``fill`` when there is any left (consumed)."""
    out, pos = [], 0
    for m in _SLOT.finditer(pattern):
        out.append(re.escape(pattern[pos:m.start()]))
        if m.group(0) == "*":
            out.append(".*")
        elif fill:
            out.append(re.escape(fill.pop(0)))
        else:
            alts = m.group(1)
            out.append("(" + ("|".join(re.escape(a) for a in alts.split("|")) if alts else ".*") + ")")
        pos = m.end()
    out.append(re.escape(pattern[pos:]))
    return re.compile("".join(out))


def resolve(doc: Any, path: str, fill: Sequence[str] = ()) -> list[tuple[tuple[str, ...], Any]]:
    """Every figure ``path`` names in the JSON document ``doc``: (captures, value) pairs.
    ``fill`` replaces the path's captures in order (a :class:`Ref` path)."""
    left = list(fill)
    found: list[tuple[tuple[str, ...], Any]] = [((), doc)]
    for step in _split(path):
        m = _STEP.match(step)
        if m is None:
            raise ValueError(f"figure path {path!r}: bad step {step!r}")
        key_rx = _regex(m.group(1), left) if m.group(1) else None
        conds = [(field, _regex(pattern, left)) for field, pattern in _COND.findall(m.group(2))]
        nxt: list[tuple[tuple[str, ...], Any]] = []
        for caps, node in found:
            if key_rx is not None:
                items = (node.items() if isinstance(node, dict)
                         else ((str(i), v) for i, v in enumerate(node)) if isinstance(node, list) else ())
                for k, v in items:
                    hit = key_rx.fullmatch(str(k))
                    if hit:
                        nxt.append((caps + hit.groups(), v))
            else:
                nxt.append((caps, node))
        if conds:  # every bracket group holds on the same element of a list
            kept = []
            for caps, node in nxt:
                for v in node if isinstance(node, list) else ():
                    if not isinstance(v, dict):
                        continue
                    hits = [rx.fullmatch(str(v[field])) if field in v else None for field, rx in conds]
                    if all(hits):
                        kept.append((caps + tuple(g for h in hits if h for g in h.groups()), v))
            nxt = kept
        found = nxt
    return found


def _number(value: Any) -> float | bool | None:
    """A figure as a number (bools kept), None when it is not one (null, text, NaN)."""
    if isinstance(value, bool):
        return value
    if isinstance(value, int | float) and math.isfinite(value):
        return float(value)
    return None


# ------------------------------------------------------------------ evaluation


@dataclass(frozen=True)
class Row:
    """One target on one figure: its label (captures), value, the limit's value, status."""

    target: Any
    captures: tuple[str, ...]
    value: float | bool | None
    limit: float | bool | None
    status: str

    @property
    def figure(self) -> str:
        what = str(self.target.what)
        return what.format(*self.captures) if self.captures else what.replace("{}", "*")


def evaluate(target: Any, doc: Any | None) -> list[Row]:
    """The rows of ``target`` on the bench's JSON document ``doc`` (None: no file)."""
    lim = target.limit
    if target.figure is None or doc is None:
        return [Row(target, (), None, None if isinstance(lim, Ref) else lim, MISS)]
    hits = resolve(doc, target.figure)
    capturing = bool(hits) and bool(hits[0][0])
    if not capturing and len(hits) > 1:
        raise ValueError(f"target {target.key}: {target.figure} names {len(hits)} figures")
    rows = []
    for caps, raw in hits:
        value = _number(raw)
        if isinstance(lim, Ref):
            refs = resolve(doc, lim.path, caps)
            limit = _number(refs[0][1]) if len(refs) == 1 else None
        else:
            limit = lim
        if value is None and capturing:
            continue  # the same target on every match: only where the bench measured it
        if value is None or limit is None:
            rows.append(Row(target, caps, value, limit, MISS))
        else:
            rows.append(Row(target, caps, value, limit, PASS if target.met(value, limit) else MISS))
    return rows or [Row(target, (), None, None if isinstance(lim, Ref) else lim, MISS)]


def load(bench: str | None, results: Path = RESULTS) -> Any | None:
    """bench/results/<bench>.json, None when there is none."""
    path = results / f"{bench}.json"
    return json.loads(path.read_text()) if bench and path.exists() else None


def all_rows(results: Path = RESULTS) -> list[Row]:
    """Every target of bench/targets.py on the results in ``results``, in declaration order."""
    docs: dict[str | None, Any] = {}
    rows = []
    for t in TARGETS.values():
        if t.bench not in docs:
            docs[t.bench] = load(t.bench, results)
        rows += evaluate(t, docs[t.bench])
    return rows


# ------------------------------------------------------------------ text


def _fmt(x: float | bool | None, unit: str = "") -> str:
    """A figure as the tables print it: 4 significant digits, whole numbers in full."""
    if x is None:
        return NOT_MEASURED
    if isinstance(x, bool):
        return "yes" if x else "no"
    text = f"{x:.0f}" if x == round(x) and abs(x) < 1e9 else f"{x:.4g}"
    return text + (f" {unit}" if unit else "")


def target_text(row: Row) -> str:
    """The target of ``row``, with the value of a limit that is another figure."""
    t = row.target
    if isinstance(t.limit, Ref):
        return f"{t.text} ({_fmt(row.limit, t.unit)})"
    return str(t.text)


def missed_lines(rows: Sequence[Row]) -> Iterator[str]:
    """One line per row marked miss: bench, figure, value, target (source)."""
    for r in rows:
        if r.status == MISS:
            yield (f"{r.target.bench or 'no bench'}: {r.figure}: {_fmt(r.value, r.target.unit)} "
                   f"(target {target_text(r)}; {r.target.source})")


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def _bench_line(name: str) -> str:
    """The first paragraph of bench/<name>.py's docstring (what the bench measures), one line."""
    path = REPO / "bench" / f"{name}.py"
    doc = ast.get_docstring(ast.parse(path.read_text())) if path.exists() else None
    if not doc:
        return ""
    text = " ".join(doc.strip().split("\n\n")[0].split()).replace("``", "`")
    return text if text.endswith(".") else text + "."


def document(rows: Sequence[Row], results: Path = RESULTS) -> str:
    """docs/results.md for ``rows`` and the bench results in ``results``."""
    n_pass = sum(r.status == PASS for r in rows)
    n_unmeasured = sum(r.value is None for r in rows)
    lines = [
        "# Results: the benches against their targets",
        "",
        "Generated by `python tools/targets.py` from `bench/results/*.json` (each bench's last run) "
        "and the targets declared once in `bench/targets.py`; do not edit by hand. "
        "`python tools/targets.py --missed` prints every row below marked miss, one line each.",
        "",
        "Re-run a bench with `PYTHONPATH=. .venv/bin/python bench/<name>.py`; it writes "
        "`bench/results/<name>.json` and its full tables, `bench/results/<name>.md`. Then re-run "
        "`tools/targets.py`. Times depend on the machine and its load: the speed benches print a "
        "machine reference (`bench/machine.py`, nanoseconds per iteration of a plain Python float "
        "loop) beside their figures, which scale with it. A target whose figure the bench's JSON does "
        "not hold is *not measured* and marked miss.",
        "",
        f"{len(rows)} rows: {n_pass} pass, {len(rows) - n_pass} miss ({n_unmeasured} of them not measured).",
    ]
    benches = sorted(p.stem for p in results.glob("*.json"))
    order = list(dict.fromkeys([t.bench for t in TARGETS.values() if t.bench] + benches))
    lines += ["", "| bench | target rows | pass | miss |", "|---|---|---|---|"]
    for bench in [*order, None]:
        mine = [r for r in rows if r.target.bench == bench]
        if mine:
            n = sum(r.status == PASS for r in mine)
            name = f"[{bench}](#{bench})" if bench else "[no bench yet](#targets-no-bench-measures-yet)"
            lines.append(f"| {name} | {len(mine)} | {n} | {len(mine) - n} |")
    for bench in order:
        mine = [r for r in rows if r.target.bench == bench]
        about = _bench_line(bench)
        lines += ["", f"## {bench}", "", f"`bench/{bench}.py`: " + (about or "")]
        table = results / f"{bench}.md"
        lines[-1] += (f" Full tables: [bench/results/{bench}.md](../bench/results/{bench}.md)."
                      if table.exists() else " No results yet.")
        if not mine:
            lines += ["", "No target."]
            continue
        lines += ["", "| figure | measured | target | pass / miss | source |", "|---|---|---|---|---|"]
        for r in mine:
            mark = "pass" if r.status == PASS else f"**{r.status}**"
            lines.append(f"| {_cell(r.figure)} | {_cell(_fmt(r.value, r.target.unit))} | "
                         f"{_cell(target_text(r))} | {mark} | {r.target.source} |")
    nobench = [r for r in rows if not r.target.bench]
    if nobench:
        lines += ["", "## Targets no bench measures yet", "", "| figure | target | pass / miss | source |",
                  "|---|---|---|---|"]
        lines += [f"| {_cell(r.figure)} | {_cell(target_text(r))} | **{r.status}** | {r.target.source} |"
                  for r in nobench]
    return "\n".join(lines) + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    what = ap.add_mutually_exclusive_group()
    what.add_argument("--write", action="store_true", help="write docs/results.md (the default)")
    what.add_argument("--check", action="store_true", help="exit 1 if docs/results.md is not up to date")
    what.add_argument("--missed", action="store_true", help="print every missed target, one line each")
    args = ap.parse_args(argv)
    rows = all_rows()
    if args.missed:
        for line in missed_lines(rows):
            print(line)
        return 0
    text = document(rows)
    if args.check:
        if not DOC.exists() or DOC.read_text() != text:
            print("docs/results.md differs from bench/results (run python tools/targets.py)")
            return 1
        return 0
    DOC.write_text(text)
    n_miss = sum(r.status == MISS for r in rows)
    print(f"docs/results.md: {len(rows)} target rows, {n_miss} miss")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
