#!/usr/bin/env python3
"""Dry-runs every workflow example in README.md and docs/*.md (issue 30): a ```yaml block that is
a whole workflow (it starts with `version:`) is planned as it is; a block of stage lines only is
spliced into the default workflow (workflows/apophis-2029-quick.yaml) in place of or beside its
stages. Each must plan (`tidepile run -n`, exit 0): a parameter or an input name a stage does not
take, or a missing input, fails here.
    check_doc_examples.py SOURCE_DIR BIN_DIR"""
import pathlib
import re
import subprocess
import sys
import tempfile

import yaml

BLOCK = re.compile(r"^```yaml\n(.*?)^```", re.S | re.M)


def examples(root):
    for doc in [root / "README.md", *sorted((root / "docs").glob("*.md"))]:
        for m in BLOCK.finditer(doc.read_text()):
            line = doc.read_text()[:m.start()].count("\n") + 1
            yield f"{doc.relative_to(root)}:{line}", m.group(1)


def as_workflow(text, root):
    if re.match(r"\s*version:", text):
        return text
    base = yaml.safe_load((root / "workflows/apophis-2029-quick.yaml").read_text())
    base["stages"].update(yaml.safe_load(text))
    return yaml.safe_dump(base, sort_keys=False)


def main(source, bin_dir):
    root = pathlib.Path(source)
    problems, checked = [], 0
    with tempfile.TemporaryDirectory(prefix="tidepile-doc-examples-") as work:
        for where, text in examples(root):
            wf = pathlib.Path(work, f"example-{checked}.yaml")
            wf.write_text(as_workflow(text, root))
            checked += 1
            done = subprocess.run([str(pathlib.Path(bin_dir, "tidepile").resolve()), "run", "-n", wf.name, "--store", "store"],
                                  cwd=work, capture_output=True, text=True)
            if done.returncode != 0:
                problems.append(f"{where}: the example does not plan (exit {done.returncode}): "
                                f"{(done.stderr or done.stdout).strip()}")
    for p in problems:
        print(p)
    print(f"{checked} workflow examples in README.md and docs/ dry-run: {len(problems)} problems")
    return 1 if problems or checked == 0 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
