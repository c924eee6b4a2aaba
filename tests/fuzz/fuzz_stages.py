#!/usr/bin/env python3
"""Fuzz batch of every reader and parser (issue 29): a deterministic mutator of its own over a seed
corpus of valid files that the batch makes itself, fed to the real stage executables.

Each target is one reader: an input of one stage (an HDF5 artifact by kind, a checkpoint, a stage's
--config YAML, a workflow YAML). A case mutates the target's seed (bit flips, truncation, a dataset
removed, its shape or dtype changed, NaN and inf, attributes broken; for YAML duplicated keys,
hostile scalars, broken structure) and runs the stage on it. A case passes when the stage exits 0,
or exits 2 with an "[error]" line; it is a finding when it exits 1, dies of a signal, hangs past
the timeout, or exits 2 without saying why. Findings are kept (file, command, output) under
--keep.

With --wrapper (e.g. valgrind's memcheck, exiting with MEMORY_ERROR_EXIT on a report) each stage
runs under that command, and that exit code is a finding too; --per-target N then gives every
target its seed and N mutated cases, in place of --cases drawn by weight.

    fuzz_stages.py --bin BUILD/bin [--cases 3000] [--seed 1] [--jobs 2] [--keep DIR] [--only TARGET]
                   [--wrapper "valgrind --error-exitcode=99 -q"] [--per-target N]

Exit code 1 when there is a finding, 0 otherwise. The same seed gives the same cases."""
import argparse
import concurrent.futures
import os
import pathlib
import random
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import h5py
import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "scripts"))
import artifact_seal  # noqa: E402  (the seal of tidepile's artifacts, scripts/artifact_seal.py)

# --- seeds ------------------------------------------------------------------------------------

BODY = ["--set", "sphere_count=50"]
PILE = ["--set", "free_grains=20", "--set", "floor_radius=0.2", "--set", "outlet_radius=0.06", "--set",
        "top_radius=0.1", "--set", "gravity=1e-3", "--set", "outlet_height=0.08", "--set", "cone_height=0.08",
        "--set", "material=gravel"]
LOCAL = ["--threads", "1", "--set", "start_distance=5.605", "--set", "end_distance=5.605", "--set", "hold=0.2"]


def stage(bin_dir, name):
    return str(pathlib.Path(bin_dir, "tidepile-" + name))


def run(command, cwd, timeout=120):
    done = subprocess.run(command, cwd=cwd, capture_output=True, text=True, timeout=timeout)
    if done.returncode != 0:
        sys.exit(f"seed command failed ({done.returncode}): {' '.join(command)}\n{done.stdout}{done.stderr}")


def checkpoint_of(command, out, cwd):
    """Runs `command` and kills it as soon as its checkpoint is on disk; returns the checkpoint."""
    checkpoint = pathlib.Path(cwd, out + ".checkpoint.h5")
    process = subprocess.Popen(command, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 60
    while not checkpoint.exists() and process.poll() is None and time.time() < deadline:
        time.sleep(0.01)
    process.kill()
    process.wait()
    if not checkpoint.exists():
        sys.exit(f"no checkpoint from {' '.join(command)}")
    return checkpoint


# A workflow the runner really runs (store, cache, manifest), over a matrix, in a few seconds.
TINY_RUN = """version: 1
description: a small body and its flyby, over two sphere counts
matrix:
  spheres: [40, 50]
stages:
  body:
    run: rubblepile
    params: {sphere_count: "${spheres}"}
  flyby:
    run: flyby
    inputs: {body: body}
"""


def make_seeds(bin_dir, seeds):
    """Small valid files of every kind, made by the stages themselves."""
    s = lambda name: stage(bin_dir, name)  # noqa: E731
    run([s("rubblepile"), "--quiet", *BODY, "--out", "body.h5"], seeds)
    run([s("flyby"), "--quiet", "--in", "body=body.h5", "--out", "flyby.h5"], seeds)
    run([s("forcing"), "--quiet", "--set", "map_longitudes=4", "--set", "map_latitudes=3", "--in", "body=body.h5",
         "--in", "flyby=flyby.h5", "--out", "forcing.h5"], seeds)
    run([s("sandpile"), "--quiet", *PILE, "--out", "pile.h5"], seeds)
    local = [s("local"), "--quiet", *LOCAL, "--in", "sandpile=pile.h5", "--in", "forcing=forcing.h5"]
    run([*local, "--out", "local.h5"], seeds)
    run([*local, "--set", "no_flyby=true", "--out", "reference.h5"], seeds)
    shutil.copy(checkpoint_of([*local, "--set", "hold=30", "--set", "checkpoint_interval=0.05", "--out", "cp.h5"],
                              "cp.h5", seeds), pathlib.Path(seeds, "local.checkpoint.h5"))
    shutil.copy(checkpoint_of([s("sandpile"), "--quiet", "--threads", "1", *PILE, "--set",
                               "checkpoint_interval=0.02", "--out", "bp.h5"], "bp.h5", seeds),
                pathlib.Path(seeds, "sandpile.checkpoint.h5"))
    pathlib.Path(seeds, "tiny-run.yaml").write_text(TINY_RUN)
    for name in ("params", "local", "sandpile", "forcing"):
        text = subprocess.run([s(name), "--print-params"], capture_output=True, text=True, check=True).stdout
        pathlib.Path(seeds, name + ".yaml").write_text(text)


# --- targets ----------------------------------------------------------------------------------
# (name, seed file, weight, command, placed as): the command names the mutated file {case}, or the
# stage finds it under the name it is placed as; @FILE is a seed left as it is.

def targets(bin_dir, source_dir):
    s = lambda name: stage(bin_dir, name)  # noqa: E731
    local = [s("local"), "--quiet", *LOCAL]
    workflows = sorted(pathlib.Path(source_dir, "workflows").glob("*.yaml"))
    t = [
        ("body>flyby", "body.h5", 4, [s("flyby"), "--quiet", "--in", "body={case}", "--out", "out.h5"]),
        ("body>forcing", "body.h5", 1, [s("forcing"), "--quiet", "--set", "map_longitudes=4", "--set",
                                        "map_latitudes=3", "--in", "body={case}", "--in", "flyby=@flyby.h5",
                                        "--out", "out.h5"]),
        ("flyby>forcing", "flyby.h5", 3, [s("forcing"), "--quiet", "--set", "map_longitudes=4", "--set",
                                          "map_latitudes=3", "--in", "body=@body.h5", "--in", "flyby={case}",
                                          "--out", "out.h5"]),
        ("sandpile>local", "pile.h5", 2, [*local, "--in", "sandpile={case}", "--in", "forcing=@forcing.h5",
                                          "--out", "out.h5"]),
        ("forcing>local", "forcing.h5", 1, [*local, "--in", "sandpile=@pile.h5", "--in", "forcing={case}",
                                            "--out", "out.h5"]),
        # a checkpoint is read from where --resume looks for it: <out>.checkpoint.h5
        ("checkpoint>local", "local.checkpoint.h5", 2,
         [*local, "--set", "hold=30", "--set", "checkpoint_interval=0.05", "--in", "sandpile=@pile.h5", "--in",
          "forcing=@forcing.h5", "--resume", "--out", "cp.h5"], "cp.h5.checkpoint.h5"),
        ("checkpoint>sandpile", "sandpile.checkpoint.h5", 1,
         [s("sandpile"), "--quiet", "--threads", "1", *PILE, "--set", "checkpoint_interval=0.02", "--resume",
          "--out", "bp.h5"], "bp.h5.checkpoint.h5"),
        ("local>avalanche", "local.h5", 3, [s("avalanche"), "--quiet", "--in", "local={case}", "--in",
                                            "reference=@reference.h5", "--out", "out.h5"]),
        ("sandpile>avalanche", "pile.h5", 1, [s("avalanche"), "--quiet", "--in", "local=@local.h5", "--in",
                                              "reference=@reference.h5", "--in", "sandpile={case}", "--out",
                                              "out.h5"]),
        ("params.yaml", "params.yaml", 6, [s("params"), "--config", "{case}", "--print-params"]),
        ("local.yaml", "local.yaml", 3, [s("local"), "--config", "{case}", "--print-params"]),
        ("sandpile.yaml", "sandpile.yaml", 2, [s("sandpile"), "--config", "{case}", "--print-params"]),
        ("forcing.yaml", "forcing.yaml", 2, [s("forcing"), "--config", "{case}", "--print-params"]),
    ]
    tidepile = str(pathlib.Path(bin_dir, "tidepile"))
    for wf in workflows:
        t.append(("workflow:" + wf.stem, str(wf), 0.25, [tidepile, "run", "--dry-run", "--store", "store", "{case}"]))
    # Last, with weight 0: --per-target runs it (the runner's store and manifest code under the
    # wrapper) and the batch drawn by weight, its sequence unchanged, does not.
    t.append(("run:tiny", "tiny-run.yaml", 0, [tidepile, "run", "--store", "store", "{case}"]))
    return [target if len(target) == 5 else (*target, None) for target in t]


# --- mutators ---------------------------------------------------------------------------------

HOSTILE_SCALARS = ["", "~", "null", "nan", ".nan", ".inf", "-.inf", "1e400", "-1e309", "0", "-1", "1e-320",
                   "9223372036854775808", "0x10", "true", "[", "]", "{", "}", "{a: 1}", "[1, 2]", "[[]]", "'", '"',
                   "!!binary AAAA", "*alias", "&anchor x", "? x", "- x", "x: y: z", "%YAML 1.2", "---", "...",
                   "\\u0000", "a" * 5000, "é\u00e9\u2603", "${axis}", "../../etc", "/dev/zero", "|", ">"]


def mutate_bytes(data, rng):
    data = bytearray(data)
    choice = rng.randrange(3)
    if choice == 0 and data:  # bit flips
        for _ in range(rng.randint(1, 8)):
            i = rng.randrange(len(data))
            data[i] ^= 1 << rng.randrange(8)
    elif choice == 1:  # truncation
        data = data[: rng.randrange(len(data) + 1)]
    else:  # a run of bytes overwritten
        i = rng.randrange(max(1, len(data)))
        data[i:i + 8] = bytes(rng.randrange(256) for _ in range(8))
    return bytes(data)


def datasets_of(f):
    found = []
    f.visititems(lambda name, obj: found.append(name) if isinstance(obj, h5py.Dataset) else None)
    return sorted(found)


def replace(f, name, data):
    attrs = dict(f[name].attrs)
    del f[name]
    f[name] = data
    for k, v in attrs.items():
        f[name].attrs[k] = v


def mutate_h5(path, rng):
    """One mutation of an HDF5 file, in place. A byte-level one models damage on disk, which the
    seal catches; a structural one (h5py) models a writer that wrote wrong content, so the file is
    sealed again and the readers' own checks must catch it."""
    kind = rng.choice(["bytes", "remove", "shape", "dtype", "nonfinite", "extreme", "attribute", "empty", "group",
                       "string", "scalar"])
    if kind == "bytes":
        path.write_bytes(mutate_bytes(path.read_bytes(), rng))
        return kind
    kind = mutate_structure(path, kind, rng)
    artifact_seal.reseal(str(path))
    return kind


def mutate_structure(path, kind, rng):
    with h5py.File(path, "r+") as f:
        names = datasets_of(f)
        name = rng.choice(names)
        data = f[name][()]
        numeric = isinstance(data, np.ndarray) and data.dtype.kind in "fiu"
        if kind == "remove":
            del f[name]
        elif kind == "shape" and isinstance(data, np.ndarray) and data.ndim > 0:
            how = rng.randrange(4)
            if how == 0:
                replace(f, name, data[:-1])
            elif how == 1:
                replace(f, name, np.concatenate([data, data[-1:]]) if len(data) else data)
            elif how == 2:
                replace(f, name, data.T.copy() if data.ndim == 2 else data.reshape(-1, 1))
            else:
                replace(f, name, data.reshape(-1))
        elif kind == "dtype" and numeric:
            target = rng.choice([np.float32, np.int64, np.int32, np.uint8, np.float64])
            with np.errstate(invalid="ignore", over="ignore"):  # NaN or 1e300 into an int: on purpose
                replace(f, name, data.astype(target))
        elif kind in ("nonfinite", "extreme") and numeric and data.size:
            flat = data.astype(np.float64).reshape(-1)
            value = rng.choice([np.nan, np.inf, -np.inf] if kind == "nonfinite" else
                               [0.0, -1.0, 1e308, -1e308, 1e-308, 1e12, -1e12, 2.0 ** 63])
            flat[rng.randrange(flat.size)] = value
            edited = flat.reshape(data.shape)  # NaN and inf as float64; an extreme value in the dataset's own dtype
            with np.errstate(invalid="ignore", over="ignore"):  # 1e308 into an int wraps, on purpose
                replace(f, name, edited.astype(data.dtype) if kind == "extreme" else edited)
        elif kind == "attribute":
            attr = rng.choice(["schema", "schema_version", "parameters_yaml", "input_hashes_yaml", "wall_time_s",
                               "producer"])
            how = rng.randrange(3)
            if how == 0 and attr in f.attrs:
                del f.attrs[attr]
            elif how == 1:
                f.attrs[attr] = rng.choice(HOSTILE_SCALARS)
            else:
                f.attrs[attr] = rng.choice([-1, 0, 99, 1.5])
        elif kind == "empty" and isinstance(data, np.ndarray):
            replace(f, name, np.zeros((0,) + data.shape[1:], data.dtype))
        elif kind == "group":
            del f[name]
            f.create_group(name)
        elif kind == "string":
            replace(f, name, rng.choice(HOSTILE_SCALARS))
        elif kind == "scalar" and numeric:
            replace(f, name, data.reshape(-1)[0] if data.size else 0.0)
        else:  # the chosen mutation does not apply to this dataset: remove it instead
            del f[name]
            kind = "remove"
    return kind


def mutate_yaml(text, rng):
    lines = text.splitlines()
    kind = rng.choice(["duplicate", "delete", "value", "retype", "insert", "bytes", "indent", "complex", "flow"])
    i = rng.randrange(max(1, len(lines)))
    if kind == "duplicate" and lines:
        lines.insert(rng.randrange(len(lines) + 1), lines[i])
    elif kind == "delete" and lines:
        del lines[i]
    elif kind == "value" and lines and ":" in lines[i]:
        key, _, _ = lines[i].partition(":")
        lines[i] = key + ": " + rng.choice(HOSTILE_SCALARS)
    elif kind == "retype" and lines and ":" in lines[i]:  # a value of another YAML type
        key, _, _ = lines[i].partition(":")
        lines[i] = key + ": " + rng.choice(["[a, b]", "{x: 1}", "[]", "{}", "[[1]]", "~", "[{a: 1}]", "''"])
    elif kind == "insert":
        lines.insert(i, rng.choice(HOSTILE_SCALARS) + rng.choice(["", ":", ": x", ": [", ": {"]))
    elif kind == "indent" and lines:
        lines[i] = " " * rng.randint(1, 5) + lines[i]
    elif kind == "complex":
        lines.insert(i, rng.choice(["? [a, b]\n: 1", "? {a: 1}\n: 2", "[x]: 1", "{y: 2}: 3", "<<: {a: 1}"]))
    elif kind == "flow":
        return "{" + ", ".join(line.strip() for line in lines if line.strip() and not line.startswith("#")) + "}"
    else:
        return mutate_bytes(text.encode(), rng).decode("utf-8", "replace")
    return "\n".join(lines) + "\n"


# --- cases ------------------------------------------------------------------------------------

# the exit code a --wrapper is told to give on a memory error (valgrind's --error-exitcode)
MEMORY_ERROR_EXIT = 99


def verdict(rc, output, timed_out):
    if timed_out:
        return "hang"
    if rc == MEMORY_ERROR_EXIT:
        return "memory error"
    if rc < 0:
        return f"signal {signal.Signals(-rc).name}"
    if rc == 0:
        return "ok"
    if rc == 2:
        return "refused" if "[error]" in output or "error:" in output.lower() else "exit 2 without a message"
    return f"exit {rc}"


def is_finding(result):
    """Anything but an acceptance or a refusal with a message."""
    return result not in ("ok", "refused")


def run_case(number, target, seeds, work, rng_seed, timeout, wrapper=()):
    """Case `number` of `target`; rng_seed None runs the seed itself (it must be accepted)."""
    name, seed_file, _, template, placed_as = target
    rng = random.Random(rng_seed)
    case_dir = pathlib.Path(work, f"case-{number:05d}" if number >= 0 else f"seed-{-number}")
    case_dir.mkdir(parents=True)
    seed = pathlib.Path(seed_file) if os.path.isabs(seed_file) else pathlib.Path(seeds, seed_file)
    case = case_dir / (placed_as or seed.name)
    if rng_seed is None:
        shutil.copy(seed, case)
        mutation = "none (the seed)"
    elif seed.suffix == ".h5":
        shutil.copy(seed, case)
        try:
            mutation = mutate_h5(case, rng)
        except (OSError, KeyError, ValueError, TypeError) as e:  # h5py refused the edit: the seed as is
            shutil.copy(seed, case)
            mutation = f"none ({type(e).__name__})"
    else:
        case.write_text(mutate_yaml(seed.read_text(), rng))
        mutation = "yaml"
    command = [*wrapper, *(part.replace("{case}", str(case)).replace("@", str(seeds) + "/") for part in template)]
    try:
        done = subprocess.run(command, cwd=case_dir, capture_output=True, text=True, errors="replace",
                              timeout=timeout)
        rc, output, timed_out = done.returncode, done.stdout + done.stderr, False
    except subprocess.TimeoutExpired as e:
        rc, output, timed_out = -1, str(e.stdout or "") + str(e.stderr or ""), True
    result = verdict(rc, output, timed_out)
    finding = is_finding(result)
    if not finding:
        shutil.rmtree(case_dir, ignore_errors=True)
    else:
        (case_dir / "command.txt").write_text(" ".join(command) + "\n")
        (case_dir / "output.txt").write_text(output)
    return number, name, mutation, result, output.strip().splitlines()[-1:] if output.strip() else [], case_dir


def case_plan(all_targets, seed, cases, per_target):
    """(case number, target, mutation seed): `cases` drawn by the targets' weights, or with
    per_target > 0 that many of each target in turn."""
    rng = random.Random(seed)
    if per_target > 0:
        chosen = [t for _ in range(per_target) for t in all_targets]
        return [(n, t, rng.randrange(2 ** 32)) for n, t in enumerate(chosen)]
    weights = [t[2] for t in all_targets]
    return [(n, rng.choices(all_targets, weights)[0], rng.randrange(2 ** 32)) for n in range(cases)]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--bin", required=True, help="directory of the tidepile executables")
    parser.add_argument("--source", default=str(pathlib.Path(__file__).resolve().parents[2]),
                        help="source tree (for workflows/*.yaml)")
    parser.add_argument("--cases", type=int, default=3000, help="number of cases (default 3000)")
    parser.add_argument("--seed", type=int, default=1, help="seed of the case sequence (default 1)")
    parser.add_argument("--jobs", type=int, default=2, help="cases run at once (default 2)")
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds before a case is a hang (default 60)")
    parser.add_argument("--keep", default="", help="directory that keeps the findings (default: a temporary one)")
    parser.add_argument("--only", default="", help="run only targets whose name contains this")
    parser.add_argument("--skip", default="", help="leave out targets whose name contains this")
    parser.add_argument("--wrapper", default="", help="command each stage runs under, e.g. valgrind's memcheck "
                                                      f"with --error-exitcode={MEMORY_ERROR_EXIT} (default: none)")
    parser.add_argument("--per-target", type=int, default=0,
                        help="mutated cases per target, in place of --cases drawn by weight (default: 0, by weight)")
    parser.add_argument("--log", default="", help="file that gets one line per case: target, mutation, outcome, "
                                                  "the stage's last line")
    args = parser.parse_args()

    work = pathlib.Path(args.keep) if args.keep else pathlib.Path(tempfile.mkdtemp(prefix="tidepile-fuzz-"))
    seeds = work / "seeds"
    seeds.mkdir(parents=True, exist_ok=True)
    started = time.time()
    make_seeds(args.bin, seeds)
    all_targets = [t for t in targets(args.bin, args.source)
                   if args.only in t[0] and not (args.skip and args.skip in t[0])]
    wrapper = shlex.split(args.wrapper)
    plan = case_plan(all_targets, args.seed, args.cases, args.per_target)
    tally, findings, log = {}, [], []
    with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        # Each seed as it is must be accepted, or its cases would test nothing but one refusal.
        for _, name, _, result, last, _ in pool.map(lambda t: run_case(-1 - all_targets.index(t), t, seeds, work, None,
                                                                       args.timeout, wrapper), all_targets):
            if result != "ok":
                sys.exit(f"the seed of {name} is not accepted ({result}): {' '.join(last)}")
        futures = [pool.submit(run_case, n, t, seeds, work, s, args.timeout, wrapper) for n, t, s in plan]
        for future in concurrent.futures.as_completed(futures):
            number, name, mutation, result, last, case_dir = future.result()
            tally.setdefault(name, {}).setdefault(result, 0)
            tally[name][result] += 1
            log.append((number, f"{number}\t{name}\t{mutation}\t{result}\t{' '.join(last)}"))
            if is_finding(result):
                findings.append((number, name, mutation, result, last, case_dir))
    if args.log:
        pathlib.Path(args.log).write_text("".join(line + "\n" for _, line in sorted(log)))
    print(f"fuzz batch: {len(plan)} cases, seed {args.seed}, {time.time() - started:.0f} s"
          + (f", under {args.wrapper}" if wrapper else ""))
    for name in sorted(tally):
        print(f"  {name:<28} " + ", ".join(f"{k} {v}" for k, v in sorted(tally[name].items())))
    for number, name, mutation, result, last, case_dir in sorted(findings):
        print(f"FINDING case {number} {name} ({mutation}): {result}: {' '.join(last)}  [{case_dir}]")
    if not findings and not args.keep:
        shutil.rmtree(work, ignore_errors=True)
    return 1 if findings else 0


if __name__ == "__main__":
    sys.exit(main())
