#!/usr/bin/env python3
"""Figure of the DEM time-step study from the markdown table tidepile-study-dem-dt prints:

    build/bin/tidepile-study-dem-dt | /usr/bin/python3 scripts/dem_dt_figure.py docs/img/numerics/dem-dt.png
Left: each error against t_c/dt with a dt² guide; right: the same errors against the wall time.
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

rows = [line.strip().strip("|").split("|") for line in sys.stdin if line.startswith("| ") and "---" not in line]
header, data = [c.strip() for c in rows[0]], [[c.strip() for c in r] for r in rows[1:]]
samples = np.array([float(r[0]) for r in data])
wall_ms = np.array([float(r[-1]) for r in data])
errors = {header[k]: np.array([float(r[k]) for r in data]) for k in range(1, len(header) - 1) if "error" in header[k]}
fig, (by_dt, by_time) = plt.subplots(1, 2, figsize=(10, 4))
for name, e in errors.items():
    by_dt.loglog(samples, e, "-o", ms=3, label=name)
    by_time.loglog(wall_ms, e, "-o", ms=3, label=name)
first = next(iter(errors.values()))
by_dt.loglog(samples, first[0] * (samples[0] / samples) ** 2, "k:", lw=0.8, label="∝ dt²")
by_dt.set(xlabel="steps per contact t_c/dt", ylabel="relative error", title="DEM: error against the time step")
by_time.set(xlabel="wall time of both cases [ms]", ylabel="relative error", title="DEM: error against run time")
by_dt.legend(fontsize=7)
fig.tight_layout()
fig.savefig(sys.argv[1], dpi=90, metadata={"Software": None})
