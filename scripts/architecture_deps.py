#!/usr/bin/env python3
"""The "depends on" column of docs/architecture.md's libraries table, from CMake's links.

    architecture_deps.py LINKS ARCHITECTURE_MD [--write]

LINKS is the file the configure step writes (build/architecture-links.txt: one line per library,
"name: its direct links as configured"). Without --write: exit 1, naming each row whose column
differs from CMake's (a test runs this); with --write: the column rewritten from CMake's.
"""
import re
import sys

# CMake's target names as the map writes them
EXTERNAL = {
    "Eigen3::Eigen": "Eigen",
    "spdlog::spdlog": "spdlog",
    "OpenSSL::Crypto": "OpenSSL",
    "HDF5::HDF5": "HDF5",
    "yaml-cpp": "yaml-cpp",
    "CLI11::CLI11": "CLI11",
    "OpenMP::OpenMP_CXX": "OpenMP",
}
ROW = re.compile(r"^(\| `([a-z_]+)` \|.*\| )([^|]*?)( \|)$")


def column_of(links):
    """tidepile libraries first, then the external ones, each in CMake's order."""
    ours = [link.split("::", 1)[1] for link in links if link.startswith("tidepile::")]
    theirs = [EXTERNAL.get(link, link) for link in links if not link.startswith("tidepile::")]
    return ", ".join(ours + theirs)


def read_links(path):
    expected = {}
    with open(path) as f:
        for line in f:
            name, _, links = line.strip().partition(":")
            if name:
                expected[name] = column_of(links.split())
    return expected


def main(links_path, doc_path, write):
    expected = read_links(links_path)
    with open(doc_path) as f:
        lines = f.read().split("\n")
    problems, seen = [], set()
    for k, line in enumerate(lines):
        m = ROW.match(line)
        if not m or m.group(2) not in expected:
            continue
        name = m.group(2)
        seen.add(name)
        if m.group(3) != expected[name]:
            problems.append(f"{name}: the map says '{m.group(3)}', CMake links '{expected[name]}'")
            lines[k] = m.group(1) + expected[name] + m.group(4)
    problems += [f"{name}: no row in the libraries table" for name in sorted(set(expected) - seen)]
    if write:
        with open(doc_path, "w") as f:
            f.write("\n".join(lines))
        print(f"{doc_path}: {len(problems)} rows rewritten from CMake's links")
        return 0
    for p in problems:
        print(p)
    print(f"{doc_path}: {len(expected)} libraries, {len(problems)} differ from CMake's links"
          + ("" if not problems else f" (regenerate: {sys.argv[0]} {links_path} {doc_path} --write)"))
    return 1 if problems else 0


if __name__ == "__main__":
    if len(sys.argv) not in (3, 4) or (len(sys.argv) == 4 and sys.argv[3] != "--write"):
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1], sys.argv[2], len(sys.argv) == 4))
