#!/usr/bin/env python3
"""Where a quiescent tidepile-local run spends its grain-steps (issue 31): from the run's
`--log-level debug` output, the fraction of the free grains integrated in each time bin and the
wakes (a nap's end or a thaw of frozen grains) in it.

    quiescence_cost_profile.py LOG DT_S FREE_GRAINS STEPS [BINS]

LOG: stderr of `tidepile-local ... --log-level debug`; DT_S: the run's step (its first info line);
STEPS: the run's steps including the quiet start's (the last step the log names bounds it); BINS:
20 by default. The whole pile counts as integrated from a wake, a thaw or an outgrown moving set
to the next freeze (`N grains move`) or nap. Reads the debug lines of libs/local/src/quiescence.cpp.
"""
import re
import sys

EVENT = re.compile(r"(\d+) grains move at step (\d+)|(thaws|falls asleep|wakes|outgrew its bound) at step (\d+)")


def changes(log_path, free_grains):
    """(step, grains integrated from it on, is a wake) in step order."""
    out = []
    with open(log_path) as log:
        for line in log:
            m = EVENT.search(line)
            if not m:
                continue
            if m[1]:
                out.append((int(m[2]), int(m[1]), False))
            else:
                out.append((int(m[4]), 0 if m[3] == "falls asleep" else free_grains, m[3] in ("thaws", "wakes")))
    return sorted(out)


def main(log_path, dt_s, free_grains, steps, bins=20):
    width = steps / bins
    cost, wakes = [0.0] * bins, [0] * bins

    def book(begin, end, grains):
        while begin < end:
            k = min(int(begin // width), bins - 1)
            if k < bins - 1 and (k + 1) * width <= begin:  # begin on a bin's edge, rounded below it
                k += 1
            stop = end if k == bins - 1 else min(end, (k + 1) * width)
            cost[k] += (stop - begin) * grains
            begin = stop

    grains, at = free_grains, 0
    for step, n, wake in changes(log_path, free_grains):
        book(at, step, grains)
        grains, at = n, step
        wakes[min(int(step // width), bins - 1)] += wake
    book(at, steps, grains)
    print("| simulated time [h] | grain-steps integrated | wakes |\n|---|---|---|")
    for k in range(bins):
        print(f"| {k * width * dt_s / 3600:.2f}–{(k + 1) * width * dt_s / 3600:.2f} | {cost[k] / (width * free_grains):.3f} | {wakes[k]} |")
    print(f"| all | {sum(cost) / (steps * free_grains):.3f} | {sum(wakes)} |")


if __name__ == "__main__":
    if len(sys.argv) not in (5, 6):
        sys.exit(__doc__)
    main(sys.argv[1], float(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), *(int(a) for a in sys.argv[5:]))
