#!/usr/bin/env python3
"""Store torture test (issue 29): kill -9 the runner, its stages, or both, at random points of a
small campaign, with gc and a second runner interleaved; then check the store.

At the end every entry is valid or absent (a directory under objects/ has a meta.yaml whose output
file exists and is the one the final run accepts: it reports no entry broken), every run's
manifest resolves, and a final run completes with the same content hashes as an undisturbed run
in a store of its own.

    store_torture.py BIN_DIR [--kills 50] [--seed 1]

Exit code 1 on a failed check, 0 otherwise."""
import argparse
import os
import pathlib
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import yaml

# A campaign of the stand-in stage: a (resumable, in checkpointed steps) -> b -> one gather.
WORKFLOW = """version: 1
matrix:
  x: [1, 2, 3, 4]
stages:
  a: {run: teststage, params: {value: "${x}", steps: 3, step_s: 0.04}}
  b: {run: teststage, params: {value: 10, sleep_s: 0.05}, inputs: {a: a}}
  total: {run: teststage, params: {value: 0}, inputs: {g: {gather: b}}}
"""


def tidepile(bin_dir, *args):
    return [str(pathlib.Path(bin_dir, "tidepile")), *args]


def hashes(store):
    """label -> the content hash its entry was published with, for the last manifest."""
    runs = sorted(pathlib.Path(store, "runs").glob("*/manifest.yaml"))
    manifest = yaml.safe_load(runs[-1].read_text())
    out = {}
    for instance in manifest["instances"]:
        meta = yaml.safe_load((runs[-1].parent / instance["output"]).parent.joinpath("meta.yaml").read_text())
        out[instance["label"]] = meta["output_hash"]
    return out


def children(pid):
    try:
        text = pathlib.Path(f"/proc/{pid}/task/{pid}/children").read_text()
    except OSError:
        return []
    return [int(p) for p in text.split()]


def kill(pid, sig=signal.SIGKILL):
    try:
        os.kill(pid, sig)
    except ProcessLookupError:
        pass


def start(command, cwd):
    return subprocess.Popen(command, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)


def torture(bin_dir, work, kills, rng):
    """`kills` rounds: a runner (and at times a second one and a gc) started, then one kill."""
    run = tidepile(bin_dir, "run", "wf.yaml", "-j", "2")
    tally = {"runner": 0, "stage": 0, "runner and stages": 0, "second runner": 0, "gc": 0, "after the run ended": 0}
    for _ in range(kills):
        # Once everything is cached a round would only read: --force makes it rebuild and republish.
        forced = ["--force", rng.choice(["a", "b", "total"])] if rng.random() < 0.5 else []
        first = start(run + forced, work)
        others = []
        if rng.random() < 0.3:
            others.append(start(run, work))
            tally["second runner"] += 1
        if rng.random() < 0.3:
            time.sleep(rng.uniform(0.0, 0.3))
            others.append(start(tidepile(bin_dir, "gc", "wf.yaml"), work))
            tally["gc"] += 1
        time.sleep(rng.uniform(0.02, 0.8))
        what = rng.choice(["runner", "stage", "runner and stages"])
        tally[what] += 1
        tally["after the run ended"] += first.poll() is not None
        if what == "runner":
            kill(first.pid)  # its stages run on, orphaned, into their work directories
        elif what == "stage":
            stages = children(first.pid)
            if stages:
                kill(rng.choice(stages))
        else:
            if first.poll() is None:
                os.killpg(first.pid, signal.SIGKILL)
        for p in [first, *others]:
            try:
                p.wait(timeout=60)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
    time.sleep(1.0)  # orphaned stages finish
    return tally


def check(bin_dir, work, expected):
    store = pathlib.Path(work, ".tidepile")
    problems = []
    final = subprocess.run(tidepile(bin_dir, "run", "wf.yaml", "-j", "2"), cwd=work, capture_output=True, text=True)
    if final.returncode != 0:
        problems.append(f"the final run exited {final.returncode}:\n{final.stdout}{final.stderr}")
    if "broken" in final.stdout + final.stderr:
        problems.append("the final run found broken entries:\n" + final.stdout + final.stderr)
    for entry in store.glob("objects/*/*"):
        meta = entry / "meta.yaml"
        if not meta.exists():
            problems.append(f"{entry}: an entry without meta.yaml (neither valid nor absent)")
            continue
        recorded = yaml.safe_load(meta.read_text())
        if not (entry / recorded["output_file"]).exists():
            problems.append(f"{entry}: its output {recorded['output_file']} is missing")
    for manifest in store.glob("runs/*/manifest.yaml"):
        for instance in yaml.safe_load(manifest.read_text())["instances"]:
            if instance.get("output") and not (manifest.parent / instance["output"]).exists():
                problems.append(f"{manifest}: {instance['label']} -> {instance['output']} does not resolve")
    for link in store.glob("runs/*/outputs/*/*"):
        if not link.exists():
            problems.append(f"{link}: a dead link")
    got = hashes(store) if final.returncode == 0 else {}
    if got != expected:
        problems.append(f"content hashes differ from the undisturbed run:\n  {got}\n  {expected}")
    return problems


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("bin", help="directory of tidepile and tidepile-teststage")
    parser.add_argument("--kills", type=int, default=50, help="rounds, one kill each (default 50)")
    parser.add_argument("--seed", type=int, default=1, help="seed of the kill schedule (default 1)")
    args = parser.parse_args()
    root = pathlib.Path(tempfile.mkdtemp(prefix="tidepile-torture-"))
    clean, work = root / "undisturbed", root / "tortured"
    for d in (clean, work):
        d.mkdir()
        (d / "wf.yaml").write_text(WORKFLOW)
    started = time.time()
    subprocess.run(tidepile(args.bin, "run", "wf.yaml", "-j", "2"), cwd=clean, check=True, capture_output=True)
    expected = hashes(clean / ".tidepile")
    tally = torture(args.bin, work, args.kills, random.Random(args.seed))
    problems = check(args.bin, work, expected)
    print(f"store torture: {args.kills} kills (seed {args.seed}) in {time.time() - started:.0f} s: " +
          ", ".join(f"{k} {v}" for k, v in tally.items()))
    for p in problems:
        print("FAILED:", p)
    if not problems:
        print(f"every entry valid or absent, every manifest resolves, {len(expected)} content hashes as undisturbed")
        shutil.rmtree(root, ignore_errors=True)
    else:
        print("kept:", root)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
