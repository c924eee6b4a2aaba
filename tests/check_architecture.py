#!/usr/bin/env python3
"""Checks that docs/architecture.md, the map a newcomer reads first, is true to the tree: every
library under libs/ has its row in the libraries table, every stage under apps/ and every
directory under tests/ is named, and every path the map names exists.
    check_architecture.py SOURCE_DIR"""
import pathlib
import re
import sys

TOP = ("libs/", "apps/", "docs/", "scripts/", "tests/", "schemas/", "workflows/", "bench/", "cmake/", ".ci/")


def expand(path):
    """a/{b,c}.cpp -> a/b.cpp, a/c.cpp"""
    m = re.search(r"\{([^}]*)\}", path)
    if not m:
        return [path]
    return [p for part in m.group(1).split(",") for p in expand(path[:m.start()] + part + path[m.end():])]


def main(source):
    root = pathlib.Path(source)
    text = (root / "docs/architecture.md").read_text()
    problems = []
    table = set(re.findall(r"^\| `([a-z_]+)` \|", text, re.M))
    for lib in sorted(p.name for p in (root / "libs").iterdir() if p.is_dir()):
        if lib not in table:
            problems.append(f"libs/{lib} has no row in the libraries table")
    for app in sorted(p.name for p in (root / "apps").iterdir() if p.is_dir()):
        if f"tidepile-{app}" not in text and f"apps/{app}" not in text:
            problems.append(f"apps/{app} (tidepile-{app}) is not named")
    for test_dir in sorted(p.name for p in (root / "tests").iterdir() if p.is_dir()):
        if f"tests/{test_dir}" not in text:
            problems.append(f"tests/{test_dir} is not named")
    named = 0
    for token in re.findall(r"`([^`\s]+)`", text):
        token = token.rstrip("/").split(":")[0]
        if not token.startswith(TOP) or "<" in token or "*" in token:
            continue
        for path in expand(token):
            named += 1
            if not (root / path).exists():
                problems.append(f"{path} is named but does not exist")
    for p in problems:
        print(p)
    print(f"docs/architecture.md: {len(table)} libraries, {named} paths checked, {len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
