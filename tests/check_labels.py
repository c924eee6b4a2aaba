#!/usr/bin/env python3
"""Checks that CTest's labels select what tests/*/CMakeLists.txt declares (issue 37): for every
tidepile_add_test(NAME LABELS a b ...), each of NAME's GoogleTest tests is listed by
`ctest -N -L ^a$` and `ctest -N -L ^b$`, and `ctest -N -LE slow` lists none of the slow ones.
    check_labels.py TESTS_DIR BUILD_DIR CTEST"""
import pathlib
import re
import subprocess
import sys

DECLARATION = re.compile(r"tidepile_add_test\(\s*(\w+)\s+LABELS\s+([\w\s]+?)\s+SOURCES", re.S)


OPTION_BLOCK = re.compile(r"^if\((TIDEPILE_\w+)\)\s*$(.*?)^endif\(\)", re.S | re.M)


def options_on(build_dir):
    """The TIDEPILE_* options the build was configured with (its CMakeCache.txt)."""
    cache = pathlib.Path(build_dir, "CMakeCache.txt").read_text()
    return set(re.findall(r"^(TIDEPILE_\w+):BOOL=(?:ON|1|TRUE|YES)$", cache, re.M))


def declared(tests_dir, build_dir):
    """Executable -> labels, leaving out those inside an `if(TIDEPILE_OPTION)` block the build does not
    have on (the real-cluster Slurm tests, TIDEPILE_SLURM_TESTS)."""
    on = options_on(build_dir)
    out = {}
    for cmake in pathlib.Path(tests_dir).rglob("CMakeLists.txt"):
        text = cmake.read_text()
        for option, block in OPTION_BLOCK.findall(text):
            if option not in on:
                text = text.replace(block, "")
        for name, labels in DECLARATION.findall(text):
            out[name] = labels.split()
    return out


def discovered_names(build_dir, executable):
    """The CTest names gtest_discover_tests gave an executable's tests (its <exe>[1]_tests.cmake)."""
    names = set()
    for script in pathlib.Path(build_dir, "tests").rglob(f"{executable}[[]*[]]_tests.cmake"):
        names |= set(re.findall(r"add_test\(\[(=*)\[(.*?)\]\1\]", script.read_text()))
    names = {name for _, name in names}
    if not names:
        sys.exit(f"no discovered tests for {executable} under {build_dir}/tests (is it built?)")
    return names


def ctest_names(ctest, build_dir, *selection):
    listing = subprocess.run([ctest, "--test-dir", build_dir, "-N", *selection], capture_output=True, text=True,
                             check=True).stdout
    return set(re.findall(r"Test\s+#\d+: (\S+)", listing))


def main(tests_dir, build_dir, ctest):
    declarations = declared(tests_dir, build_dir)
    if not declarations:
        sys.exit(f"no tidepile_add_test declarations found under {tests_dir}")
    problems = []
    by_label = {}
    for executable, labels in sorted(declarations.items()):
        names = discovered_names(build_dir, executable)
        for label in labels:
            selected = by_label.setdefault(label, ctest_names(ctest, build_dir, "-L", f"^{label}$"))
            missing = names - selected
            if missing:
                problems.append(f"{executable} declares '{label}' but ctest -L {label} misses {len(missing)} of its "
                                f"{len(names)} tests, e.g. {sorted(missing)[0]}")
    not_slow = ctest_names(ctest, build_dir, "-LE", "^slow$")
    for executable, labels in sorted(declarations.items()):
        if "slow" in labels:
            kept = discovered_names(build_dir, executable) & not_slow
            if kept:
                problems.append(f"{executable} is declared slow but ctest -LE slow keeps {sorted(kept)[0]}")
    for p in problems:
        print(p)
    print(f"{len(declarations)} test executables, labels {sorted(by_label)}: {len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
