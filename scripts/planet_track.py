#!/usr/bin/env python3
"""Where the planet stands in a site's sky around perigee (issue 32, the slump's direction against
the paper's §3.4 "slumped towards the direction where the planet is receding"): from a forcing
artifact, the planet's azimuth and elevation in the site's local frame (x, y horizontal, z up) at
given times from perigee, and the azimuth of its motion across the sky at perigee.

    /usr/bin/python3 scripts/planet_track.py FORCING.h5 SITE [--at MIN ...]
"""
import argparse

import h5py
import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("forcing")
    ap.add_argument("site", help="p_x, p_y or p_z")
    ap.add_argument("--at", type=float, nargs="*", default=[-60, -10, -2, -1, 0, 1, 2, 10, 60],
                    help="minutes from perigee")
    a = ap.parse_args()
    with h5py.File(a.forcing, "r") as f:
        t = f["time_from_perigee"][:]  # s
        p = f[f"sites/{a.site}/planet_position"][:]  # m, local frame
    print("min from perigee | azimuth (deg) | elevation (deg) | distance (m)")
    for m in a.at:
        i = int(np.argmin(abs(t - 60 * m)))
        x, y, z = p[i]
        print(f"{t[i] / 60:8.2f} | {np.degrees(np.arctan2(y, x)):7.1f} | "
              f"{np.degrees(np.arctan2(z, np.hypot(x, y))):6.1f} | {np.linalg.norm(p[i]):.3g}")
    i = int(np.argmin(abs(t)))
    v = (p[i + 1] - p[i - 1]) / (t[i + 1] - t[i - 1])  # central difference of the track
    print(f"the planet's motion across the sky at perigee points to azimuth "
          f"{np.degrees(np.arctan2(v[1], v[0])):.1f} deg (where it recedes)")


if __name__ == "__main__":
    main()
