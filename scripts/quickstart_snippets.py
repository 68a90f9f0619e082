#!/usr/bin/env python3
"""Keeps the C++ snippets of docs/quickstart.md identical to code that is compiled and run.

Every ```cpp block of the quick start must be preceded by a line
    <!-- snippet: examples/FILE.cpp NAME -->
and equal the regions of examples/FILE.cpp between `// [quickstart:NAME]` and `// [/quickstart]`
(all regions of that name, in file order, each dedented, joined by a blank line). The examples are built against
the installed package and run on bundled data by scripts/test.sh, so a snippet that does not
compile or is wrong fails CI.

    quickstart_snippets.py --check    exit 1 (naming the block's line) when a block differs
    quickstart_snippets.py --update   rewrite the blocks from the examples
"""
import re
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "quickstart.md"
TAG = re.compile(r"^<!-- snippet: (\S+) (\S+) -->$")
BEGIN = re.compile(r"^\s*// \[quickstart:(\S+)\]\s*$")
END = re.compile(r"^\s*// \[/quickstart\]\s*$")


def regions(path: Path, name: str) -> str:
    if not path.is_file():
        raise SystemExit(f"{DOC.relative_to(ROOT)}: snippet source {path} does not exist")
    parts, current = [], None
    for no, line in enumerate(path.read_text().splitlines(), 1):
        m = BEGIN.match(line)
        if m:
            if current is not None:
                raise SystemExit(f"{path}:{no}: region opened inside another")
            current = [] if m.group(1) == name else None
            if m.group(1) != name:
                current = "skip"
            continue
        if END.match(line):
            if isinstance(current, list):
                parts.append(textwrap.dedent("\n".join(current)))
            current = None
            continue
        if isinstance(current, list):
            current.append(line)
    if current is not None:
        raise SystemExit(f"{path}: region '{name}' is not closed")
    if not parts:
        raise SystemExit(f"{path}: no region named '{name}'")
    return "\n\n".join(p.strip("\n") for p in parts)


def main() -> int:
    mode = sys.argv[1] if len(sys.argv) > 1 else "--check"
    if mode not in ("--check", "--update"):
        print(__doc__)
        return 2
    lines = DOC.read_text().splitlines()
    out, i, bad, blocks = [], 0, 0, 0
    while i < len(lines):
        line = lines[i]
        if line.strip() == "```cpp":
            blocks += 1
            tag = TAG.match(lines[i - 1]) if i > 0 else None
            j = i + 1
            while j < len(lines) and lines[j].strip() != "```":
                j += 1
            if j == len(lines):
                print(f"{DOC.relative_to(ROOT)}:{i + 1}: unterminated ```cpp block")
                return 1
            body = "\n".join(lines[i + 1:j])
            if tag is None:
                print(f"{DOC.relative_to(ROOT)}:{i + 1}: a ```cpp block without a "
                      "'<!-- snippet: examples/FILE.cpp NAME -->' line above it is not compiled")
                bad += 1
                out.extend(lines[i:j + 1])
            else:
                want = regions(ROOT / tag.group(1), tag.group(2))
                if body != want:
                    if mode == "--check":
                        print(f"{DOC.relative_to(ROOT)}:{i + 1}: differs from {tag.group(1)} "
                              f"region '{tag.group(2)}' (run scripts/quickstart_snippets.py "
                              "--update)")
                        bad += 1
                    body = want
                out.append(line)
                out.extend(body.split("\n"))
                out.append(lines[j])
            i = j + 1
            continue
        out.append(line)
        i += 1
    if mode == "--update":
        DOC.write_text("\n".join(out) + "\n")
        print(f"quickstart snippets: {blocks} blocks written from examples/")
        return 1 if bad else 0
    print(f"quickstart snippets: {blocks - bad} of {blocks} blocks are compiled code of examples/")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
