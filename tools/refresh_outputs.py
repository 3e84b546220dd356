"""Refresh the console outputs copied into docs/*.md: each fenced block right after a comment
``<!-- output: COMMAND -->`` is replaced by what COMMAND prints now (run from the repository root, with
``python`` being this interpreter). A closing timing line (``computed in 92 s``), which differs from run
to run, is left out.

    python tools/refresh_outputs.py [docs/calibrate.md ...]   # default: every docs/*.md
"""

import re
import shlex
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MARKER = re.compile(r"^<!-- output: (?P<cmd>.+?) -->\n```\n(?P<body>.*?)^```\n", re.M | re.S)
TIMING = re.compile(r"^computed in [\d.]+ s$", re.M)


def output_of(command: str) -> str:
    argv = shlex.split(command)
    if argv[0] == "python":
        argv[0] = sys.executable
    out = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, check=True).stdout
    return TIMING.sub("", out).rstrip("\n") + "\n"


def refresh(path: Path) -> int:
    text = path.read_text()
    n = 0

    def replace(m: re.Match) -> str:
        nonlocal n
        n += 1
        print(f"{path.relative_to(ROOT)}: {m['cmd']}", file=sys.stderr)
        return f"<!-- output: {m['cmd']} -->\n```\n{output_of(m['cmd'])}```\n"

    path.write_text(MARKER.sub(replace, text))
    return n


if __name__ == "__main__":
    paths = [Path(p).resolve() for p in sys.argv[1:]] or sorted((ROOT / "docs").glob("*.md"))
    print(f"{sum(refresh(p) for p in paths)} blocks refreshed", file=sys.stderr)
