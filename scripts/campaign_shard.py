"""Commit one shard of a campaign (issue 32): its run's campaign.csv goes to
docs/results/<campaign>/<shard>.csv, and a row in that directory's README.md records when it ran,
with which code, how long its stages took and the command that reruns it.

    /usr/bin/python3 scripts/campaign_shard.py .tidepile/runs/apophis-2029-campaign.material-glass_beads \
        docs/results/apophis-2029-campaign --command "build/bin/tidepile run ... --only material=glass_beads -j 2"

A shard whose rows did not all finish is refused (exit 2) unless --partial: the analysis counts only
finished rows, but a committed table should say what the campaign has, not what a crash left."""
import argparse
import csv
import datetime
import os
import re
import shutil
import sys

import yaml

HEADER = ("| shard | rows | finished | stage time (s, the rows' summed) | wall (s) | code | committed | command |\n"
          "|---|---|---|---|---|---|---|---|\n")


def stage_versions(run_dir, manifest):
    """The version labels of the stages the shard's instances ran or reused (from the store)."""
    versions = set()
    for inst in manifest.get("instances", []):
        meta = os.path.join(run_dir, os.path.dirname(inst.get("output", "")), "meta.yaml")
        if os.path.exists(meta):
            with open(meta) as f:
                for line in f:
                    if line.startswith("version:"):
                        versions.add(line.split(":", 1)[1].strip())
                        break
    return sorted(versions)


def finished(rows):
    """Rows whose every stage ran or was cached."""
    status_columns = [c for c in rows[0] if c.endswith(".status")] if rows else []
    return [r for r in rows if all(r[c] in ("ran", "cached") for c in status_columns)]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir", help="the shard's run directory (.tidepile/runs/WORKFLOW.AXIS-VALUES...)")
    ap.add_argument("dest", help="docs/results/<campaign>")
    ap.add_argument("--command", required=True, help="the command that ran the shard")
    ap.add_argument("--wall", type=float, help="the shard's wall time in s, if measured")
    ap.add_argument("--partial", action="store_true", help="commit a shard whose rows did not all finish")
    args = ap.parse_args()
    table = os.path.join(args.run_dir, "campaign.csv")
    try:
        with open(table, newline="") as f:
            rows = list(csv.DictReader(f))
        with open(os.path.join(args.run_dir, "manifest.yaml")) as f:
            manifest = yaml.safe_load(f)
    except OSError as e:
        sys.exit(f"campaign_shard.py: {e.filename}: {e.strerror} (expected a run directory with campaign.csv)")
    done = finished(rows)
    if len(done) < len(rows) and not args.partial:
        print(f"campaign_shard.py: {table}: {len(rows) - len(done)} of {len(rows)} rows did not finish "
              f"(commit anyway with --partial)", file=sys.stderr)
        sys.exit(2)
    shard = os.path.basename(os.path.normpath(args.run_dir))
    os.makedirs(args.dest, exist_ok=True)
    shutil.copyfile(table, os.path.join(args.dest, shard + ".csv"))
    # the rows' stage times as the table records them (a stage that serves several rows, a flyby of
    # three sites, counts once per row: its runs are seconds against the local runs' minutes)
    stage_s = sum(float(r[c]) for r in done for c in r if ".wall_time_s" in c and r[c])
    row = (f"| {shard} | {len(rows)} | {len(done)} | {stage_s:.0f} | "
           f"{'' if args.wall is None else f'{args.wall:.0f}'} | {', '.join(stage_versions(args.run_dir, manifest))} | "
           f"{datetime.date.today().isoformat()} | `{args.command}` |\n")
    readme = os.path.join(args.dest, "README.md")
    text = open(readme).read() if os.path.exists(readme) else (
        f"# {os.path.basename(os.path.normpath(args.dest))}: committed shards\n\n"
        "One campaign table per shard (`scripts/campaign_shard.py`); the analysis reads them all:\n\n"
        "    build/bin/tidepile-campaign-stats $(for f in " + args.dest + "/*.csv; do echo --in table[$(basename $f .csv)]=$f; done)\n\n"
        + HEADER)
    # a shard committed again replaces its row
    text = re.sub(rf"^\| {re.escape(shard)} \|.*\n", "", text, flags=re.M)
    open(readme, "w").write(text + row)
    print(f"{shard}: {len(done)} of {len(rows)} rows finished -> {args.dest}/{shard}.csv")


if __name__ == "__main__":
    main()
