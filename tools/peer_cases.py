#!/usr/bin/env python3
"""Runs flapsim on the peer's "flap" cases (scenes/peer_flap_u*.toml, from
../shared/docs/BENCH-CASES.md) and prints each case's last-cycle mean C_L and C_D next to the
peer's, with flapsim's wall time. Standard library only.

Usage: tools/peer_cases.py [--flapsim target/release/flapsim] [CASE ...]   (cases: u1 ... u8)
"""
import argparse, csv, math, os, re, subprocess, sys, tempfile, time

PEER = {  # PteraSoftware 5.1.0 on this kind of machine (BENCH-CASES.md): C_L, C_D, process wall (s)
    "u1": (0.345, -0.127, 9.14), "u2": (0.353, -0.127, 4.54), "u3": (0.346, -0.127, 44.8),
    "u4": (0.342, -0.125, 26.0), "u5": (0.343, -0.129, 184.0), "u6": (0.340, -0.136, 7.0),
    "u7": (0.381, -0.130, 26.3), "u8": (0.334, 0.008, 8.7),
}


def coefficients(csv_path, air_dir, area, q):
    """Last-cycle means of C_L, C_D from the wing force columns (T = 1 s, rows of [2, 3) s...)."""
    rows = list(csv.DictReader(open(csv_path)))
    t_end = float(rows[-1]["t [s]"])
    last = [r for r in rows if t_end - 1.0 - 1e-9 <= float(r["t [s]"]) < t_end - 1e-9]
    dx, dz = air_dir
    lift_dir = (-dz * dx * 0 + (0 - (1 * dz) * dx), 1 - dz * dz)  # Z - (Z.d) d, in (x, z)
    n = math.hypot(*lift_dir)
    lift_dir = (lift_dir[0] / n, lift_dir[1] / n)
    cl = cd = 0.0
    for r in last:
        fx = sum(float(r[f"wing_{w}_force_x [N]"]) for w in ("left", "right"))
        fz = sum(float(r[f"wing_{w}_force_z [N]"]) for w in ("left", "right"))
        cl += (fx * lift_dir[0] + fz * lift_dir[1]) / (q * area)
        cd += (fx * dx + fz * dz) / (q * area)
    return cl / len(last), cd / len(last)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--flapsim", default="target/release/flapsim")
    ap.add_argument("cases", nargs="*", default=sorted(PEER))
    args = ap.parse_args()
    print(f"{'case':5} {'C_L':>8} {'peer':>7} {'diff %':>7} {'C_D':>8} {'peer':>7} {'diff %':>7} {'wall s':>7} {'peer s':>7} {'ratio':>6}")
    for case in args.cases:
        scene = f"scenes/peer_flap_{case}.toml"
        text = open(scene).read()
        direction = [float(v) for v in re.search(r"direction = \[([^\]]*)\]", text).group(1).split(",")]
        area = 8.0 if "mirror = true" in text else 4.0
        with tempfile.TemporaryDirectory() as out:
            start = time.perf_counter()
            subprocess.run([args.flapsim, "run", scene, "--out", out, "--quiet"], check=True,
                           stderr=subprocess.DEVNULL, env=dict(os.environ, XDG_RUNTIME_DIR=os.environ.get("XDG_RUNTIME_DIR", "/tmp")))
            wall = time.perf_counter() - start
            cl, cd = coefficients(os.path.join(out, "timeseries.csv"), (direction[0], direction[2]), area, 0.5 * 1.225 * 100.0)
        pcl, pcd, pwall = PEER[case]
        print(f"{case:5} {cl:8.4f} {pcl:7.3f} {100 * (cl - pcl) / abs(pcl):7.1f} {cd:8.4f} {pcd:7.3f} {100 * (cd - pcd) / abs(pcd):7.1f} {wall:7.2f} {pwall:7.1f} {pwall / wall:6.1f}")


if __name__ == "__main__":
    sys.exit(main())
