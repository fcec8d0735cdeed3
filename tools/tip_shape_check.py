#!/usr/bin/env python3
"""The butterfly outline's tip as the vortex lattice sees it (docs/VORTEX.md, "The trailing-edge
line's core"): one flat wing with the outline of scenes/butterfly_vortex.toml, 20 strips x 1
element, in a prescribed wake (scenes/validation/steady_rectangle.toml with the planform
replaced), with the slanted tip (trailing tip corner at 0.98 of the span) and the square one
(1.00), at 5 and 31 deg. Prints flapsim's total normal force and its tip strip's load per span
against mid-span's, and the same from an independent horseshoe lattice (numpy) on flapsim's own
strip nodes: bound vortex on the quarter-chord line, collocation at three quarters of the strip's
mean chord, trailing legs to infinity along -x (so it models the wake along the chord, which is
the free stream's direction only at small incidence; it is printed at 5 deg).

    tools/tip_shape_check.py [--flapsim target/release/flapsim]
"""
import argparse, os, re, subprocess, sys, tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, HERE)
from peer_steady_wings import segment  # noqa: E402  (the project's numpy Biot-Savart segment)


def outline(tip_y):
    """The [wing.planform] table of scenes/butterfly_vortex.toml, its trailing tip corner
    [-0.10, 1.00] moved to [-0.10, tip_y]."""
    text = open(os.path.join(REPO, "scenes/butterfly_vortex.toml")).read()
    table = text[text.index("[wing.planform]") : text.index("[kinematics]")]
    corner = "  [-0.10, 1.00],"
    assert corner in table, "the shipped outline's trailing tip corner"
    return table.replace(corner, f"  [-0.10, {tip_y}],")


def scene(tip_y, alpha_deg):
    text = open(os.path.join(REPO, "scenes/validation/steady_rectangle.toml")).read()
    i, j = text.index("[wing.planform]"), text.index("[kinematics]")
    text = text[:i] + outline(tip_y) + text[j:]
    a = np.radians(alpha_deg)
    for key, value in [
        ("strips", "20"),
        ("chordwise", "1"),
        ("duration_s", "1.0"),
        ("dt_s", "0.01"),
        ("direction", f"[{-float(np.cos(a))!r}, 0.0, {float(np.sin(a))!r}]"),
    ]:
        text = re.sub(rf"(?m)^{key} = .*$", f"{key} = {value}", text)
    return text


def flapsim_loads(out, ns):
    """Total normal force (N) and load per span of every strip at the last step."""
    pressure = np.genfromtxt(os.path.join(out, "element_pressure.csv"), delimiter=",", skip_header=1)
    elements = np.genfromtxt(os.path.join(out, "elements.csv"), delimiter=",", skip_header=1)
    force = pressure[-1, 1 : 1 + ns] * elements[:ns, 3]
    width = np.abs(elements[:ns, 7] - elements[:ns, 5])
    return force.sum(), force / width, elements[:ns]


def horseshoe_loads(elements, alpha_deg, density=1.0):
    """Total normal force (N) and load per span of each strip, horseshoes on the strips' nodes."""
    ns = len(elements)
    xy = lambda cols: np.array([[x, y, 0.0] for x, y in elements[:, cols]])
    le = np.vstack([xy([4, 5]), xy([6, 7])[-1:]])
    te = np.vstack([xy([10, 11]), xy([8, 9])[-1:]])
    quarter, three_quarter = le + 0.25 * (te - le), le + 0.75 * (te - le)
    colloc = 0.5 * (three_quarter[:-1] + three_quarter[1:])
    far = np.array([-1e5, 0.0, 0.0])  # the legs' far ends, along -x
    a = np.radians(alpha_deg)
    air = np.array([-np.cos(a), 0.0, np.sin(a)])
    influence = np.zeros((ns, ns))
    for j in range(ns):
        a_far, b_far = quarter[j] * [0, 1, 1] + far, quarter[j + 1] * [0, 1, 1] + far
        u = (
            segment(colloc, a_far, quarter[j])
            + segment(colloc, quarter[j], quarter[j + 1])
            + segment(colloc, quarter[j + 1], b_far)
        )
        influence[:, j] = u[:, 2]
    gamma = np.linalg.solve(influence, -np.full(ns, air[2]))
    bound = quarter[1:] - quarter[:-1]
    force = density * np.cross(np.tile(air, (ns, 1)), bound) * gamma[:, None]
    return force[:, 2].sum(), force[:, 2] / np.abs(bound[:, 1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--flapsim", default=os.path.join(REPO, "target/release/flapsim"))
    args = ap.parse_args()
    ns = 20
    print("tip, incidence | flapsim: total normal (mN), tip strip / mid-span per span | horseshoe (5 deg)")
    with tempfile.TemporaryDirectory() as tmp:
        for alpha in (5.0, 31.0):
            for name, tip_y in (("slanted", "0.98"), ("square", "1.00")):
                path = os.path.join(tmp, f"{name}_{alpha:g}.toml")
                open(path, "w").write(scene(tip_y, alpha))
                out = os.path.join(tmp, f"{name}_{alpha:g}")
                subprocess.run([args.flapsim, "run", path, "--out", out, "--quiet"], check=True,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                total, per_span, elements = flapsim_loads(out, ns)
                line = f"{name:7s} {alpha:4.0f} deg | {1e3 * total:.4f} mN, {per_span[-1] / per_span[10]:.3f}"
                if alpha < 10:
                    h_total, h_span = horseshoe_loads(elements, alpha)
                    line += f" | {1e3 * h_total:.4f} mN, {h_span[-1] / h_span[10]:.3f}"
                print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
