#!/usr/bin/env python3
"""Writes data/yeo2011/flapsim/ (kinematics.csv, forces.csv, measurement.toml): the Yeo, Atkins &
Shyy (2011) data of data/yeo2011/ in flapsim's measurement format (docs/MEASUREMENTS.md), so that
`flapsim compare scenes/yeo2011.toml data/yeo2011/flapsim/measurement.toml` runs on it.

The published data are one phase-averaged wingbeat (t/T in [0, 0.99], 100 samples each); they are
written three times in a row (3 wingbeats at 3.3 Hz), which is what wingbeat detection and the
comparison (the first wingbeat left out) need. Pressures stay in inches of water (the header says
so); ports are the README's table; `[rig] rigid_wings = true` and `flat_wings = true`, as the README describes the wing.
"""
import csv, os

HERE = os.path.join(os.path.dirname(__file__), "..", "data", "yeo2011")
OUT = os.path.join(HERE, "flapsim")
T = 1.0 / 3.3
PORTS = [("blue", "leading", 0.012, 0.036), ("blue", "middle", 0.036, 0.036), ("blue", "trailing", 0.060, 0.036),
         ("orange", "leading", 0.01308, 0.107), ("orange", "middle", 0.0342, 0.107), ("orange", "trailing", 0.05532, 0.107),
         ("green", "leading", 0.01569, 0.1775), ("green", "middle", 0.03069, 0.176), ("green", "trailing", 0.04569, 0.162825)]


def series(name):
    rows = [(max(0.0, float(a)), float(b)) for a, b in csv.reader(open(os.path.join(HERE, name))) if a.strip()]
    return rows


def main():
    os.makedirs(OUT, exist_ok=True)
    beta = series("measured_wing_positions.csv")
    with open(os.path.join(OUT, "kinematics.csv"), "w") as f:
        f.write("t [s],beta [deg]\n")
        for k in range(3):
            for ph, v in beta:
                f.write(f"{(k + ph) * T:.9f},{v}\n")
    ports = [series(f"{s}_{p}_point_experimental_pressures.csv") for s, p, _, _ in PORTS]
    with open(os.path.join(OUT, "forces.csv"), "w") as f:
        f.write("t [s]," + ",".join(f"p_{s}_{p} [inAq]" for s, p, _, _ in PORTS) + "\n")
        for k in range(3):
            for i in range(len(ports[0])):
                f.write(f"{(k + ports[0][i][0]) * T:.9f}," + ",".join(str(col[i][1]) for col in ports) + "\n")
    with open(os.path.join(OUT, "measurement.toml"), "w") as f:
        f.write("# Written by tools/yeo2011_to_flapsim.py from data/yeo2011/ (see its docstring).\n")
        f.write('[files]\nkinematics = "kinematics.csv"\nforces = "forces.csv"\n\n[ports]\n')
        for s, p, x, y in PORTS:
            f.write(f"{s}_{p} = {{ x_from_leading_edge_m = {x}, y_m = {y} }}\n")
        # the README: a rigid flat plate; the diagnosis then offers no wing deformation or camber
        f.write("\n[rig]\nrigid_wings = true\nflat_wings = true\n")


if __name__ == "__main__":
    main()
