"""Splice the benchmark tables of bench/results/*.md into README.md.

README.md marks each table with ``<!-- bench:NAME -->`` ... ``<!-- /bench:NAME -->``; this
replaces what stands between the markers with bench/results/NAME.md, so every figure in
the README is the output of a bench run on the current code (re-run the bench, then this).

    python tools/readme_results.py           # rewrite README.md
    python tools/readme_results.py --check   # exit 1 if README.md differs from bench/results
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
MARK = re.compile(r"(<!-- bench:([\w-]+) -->\n)(.*?)(<!-- /bench:\2 -->)", re.S)


def spliced(text: str) -> str:
    """``text`` with every marked table replaced by its bench/results/NAME.md."""
    def repl(m: re.Match[str]) -> str:
        path = REPO / "bench" / "results" / f"{m.group(2)}.md"
        if not path.exists():
            raise SystemExit(f"README.md: bench:{m.group(2)}: {path} does not exist "
                             f"(run bench/{m.group(2)}.py)")
        return m.group(1) + path.read_text().rstrip("\n") + "\n" + m.group(4)
    return MARK.sub(repl, text)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true")
    args = ap.parse_args()
    readme = REPO / "README.md"
    old = readme.read_text()
    new = spliced(old)
    if args.check:
        if new != old:
            print("README.md differs from bench/results (run tools/readme_results.py)")
            return 1
        return 0
    readme.write_text(new)
    print(f"README.md: {len(MARK.findall(old))} tables from bench/results")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
