#!/usr/bin/env python3
"""Synthetic marker tracks of a flexible flapping wing with known truth, written independently
of flapsim (numpy only; nothing is taken from flapsim's code).

The wing (a Dove-like left wing, seed 001's layout: 17 markers, seven on the leading edge,
five on the trailing edge, five where the ribs cross the oblique rod) is flat at rest, in
material coordinates X (forward; the leading edge is the line X = 0) and Y (root to tip, the
root on the flap axis). Its motion, for the material point (X, Y), s = Y / R:

- spanwise twist about the leading edge by theta(t, Y) = twist * s * h(w t), h a smooth
  odd-harmonic wave that peaks early in each half-stroke and recovers slowly (seed 001,
  Fig. 10), positive trailing edge up (nose down) in the downstroke:
  (X, Y, 0) -> (X cos theta, Y, -X sin theta);
- flapping about the rig's x axis by phi(t, Y) = A (1 + expand s^2) cos(w t - lag s^2) + mean
  (the outer wing lags the root and travels further; the drive's Hall sensor reads phi(t, 0)).

Positions, velocities and accelerations are analytic (the chain rule written out below). The
mass model is the generator's own: the film (the polygon through the outline markers) of
uniform surface density, integrated by a Gauss-Legendre rule on the Duffy-collapsed fan
triangles (16 x 16 points each); each rod straight in material coordinates between its
markers, Gauss-Legendre with 8 points per span; the rods' true linear densities are the
written (nominal) ones times `--glue` (the glue the description's numbers leave out), and the
weighed mass is the true total. The inertial force of a part is -sum w_i m_i a_i over its
quadrature points.

The rig frame (flapsim's markers CSV): x forward, y root to tip, z up; lengths in mm, the
flap angle in degrees. Marker noise: Gaussian, `--noise-mm` per coordinate (seed 001: 0.23
mm); the flap angle's noise `--flap-noise-deg`. `--dropout P` blanks a marker's cells on a row
with probability P.

The aerodynamic force is the generator's own quasi-steady blade-element sum (seed 001's rig
is at zero wind): along the span, Gauss-Legendre points (12 per leading-edge interval) of
strips of the film's exact chord (the leading edge X = 0 to the polygon's trailing edge).
Each strip's frame is the true surface's: span along the leading edge's tangent dp/dY,
chord along dp/dX made normal to it, normal = chord x span. Its forces, the air at rest:
- translational: 1/2 rho |u|^2 c dY (C_L e_L + C_D e_u), u the air's velocity relative to the
  leading edge in the plane normal to the span, C_L = 0.225 + 1.58 sin(2.13 a - 7.2 deg),
  C_D = 1.92 - 1.55 cos(2.04 a - 9.82 deg) (Dickinson, Lehmann & Sane 1999, a in degrees,
  folded into 0..90), e_u along u, e_L normal to u towards the side of the wing u crosses to;
- rotational: Sane & Dickinson 2002's C_rot rho |u| q c^2 dY with C_rot = pi (3/4 - 0) for
  rotation about the leading edge, q the strip's pitch rate about its span (from central
  differences of its chord direction in time), against the normal when the trailing edge
  rises relative to the leading edge;
- added mass: -rho pi c^2 / 4 dY d(v . n)/dt n, v the mid-chord's velocity (the rate by
  central differences in time).
The load cell reads both wings' aerodynamic plus inertial force (the right wing the mirror
image of the left), through a Butterworth low-pass designed here (analogue poles, bilinear
transform with pre-warping, run forward only, so it lags as a real-time filter does; seed
001: 30 Hz), sampled at `--load-cell-hz` with Gaussian noise `--load-cell-noise-gf`.

Writes markers.csv, wing.toml (the build: roles, rods, densities, weighed mass; its [rig]
names the load cell's filter), load_cell.csv (t on the markers' clock, lift and thrust in N)
and truth.csv (phase from the flap angle's maximum, per part force x, y, z in N, the wing's
total, both wings' thrust and lift; then the aerodynamic parts, their total and both wings'
aerodynamic thrust and lift) with truth.json (masses, means, the parameters).

Usage: tools/dove_markers.py --out DIR [--seed N] [--cycles 3] [--rate-hz 200] [--freq-hz 6]
       [--twist-deg 12] [--lag-rad 0.35] [--expand 0.12] [--noise-mm 0.23] [--dropout 0]
       [--glue 1.25] [--rigid] [--load-cell-hz 1000] [--load-cell-noise-gf 2]
       [--lowpass-hz 30] [--lowpass-order 2]; hidden physics for the load cell's diagnosis:
       [--hidden-translational-scale S] [--hidden-added-mass-scale S] [--clock-offset-s D]
"""

import argparse
import json
import os

import numpy as np

R = 0.30  # semispan, m (Dove: 600 mm span)
ROOT_CHORD = 0.10  # m (seed 001)


def chord(y):
    """Local chord of the planform, m (an ellipse-like taper)."""
    return ROOT_CHORD * np.sqrt(1.0 - (y / 0.33) ** 2)


def layout():
    """Marker names and material coordinates (X, Y), m; the rods; the film's outline."""
    markers = {}
    le_y = [0.0, 0.05, 0.10, 0.15, 0.20, 0.25, 0.30]
    for i, y in enumerate(le_y):
        markers[f"L{i + 1}"] = (0.0, y)
    for k in range(5):
        y = le_y[k + 1]
        markers[f"T{k + 1}"] = (-chord(y), y)
        # the oblique rod runs from the root's leading edge towards the trailing edge outboard
        markers[f"C{k + 1}"] = (-0.06 * y / 0.28, y)
    rods = [("leading", [f"L{i}" for i in range(1, 8)], 5.0e-3),
            ("oblique", ["L1"] + [f"C{k}" for k in range(1, 6)], 2.8e-3)]
    for k in range(1, 6):
        rods.append((f"rib{k}", [f"L{k + 1}", f"C{k}", f"T{k}"], 1.26e-3))
    outline = [f"L{i}" for i in range(1, 8)] + [f"T{k}" for k in range(5, 0, -1)]
    return markers, rods, outline


class Motion:
    """The wing's deformation and flapping (module docstring)."""

    def __init__(self, a):
        self.w = 2 * np.pi * a.freq_hz
        self.amp = np.radians(a.amplitude_deg)
        self.mean = np.radians(a.mean_deg)
        self.twist = 0.0 if a.rigid else np.radians(a.twist_deg)
        self.lag = 0.0 if a.rigid else a.lag_rad
        self.expand = 0.0 if a.rigid else a.expand

    def h(self, x):
        """The twist's wave and its first two derivatives in x = w t: odd harmonics only, so
        the upstroke mirrors the downstroke; the third harmonic's phase moves the peak early."""
        # sin(x + 0.15) + 0.26 sin(3x - 0.611): zero at the flap maximum, peak at 0.3 of the
        # half-stroke, a slow return to zero by its end
        a1, c3, p3 = 0.15, 0.26, -0.611
        v = np.sin(x + a1) + c3 * np.sin(3 * x + p3)
        d = np.cos(x + a1) + 3 * c3 * np.cos(3 * x + p3)
        dd = -np.sin(x + a1) - 9 * c3 * np.sin(3 * x + p3)
        return v, d, dd

    def angles(self, t, y):
        """phi, phi', phi'', theta, theta', theta'' at times t (array) and span y."""
        s = y / R
        w = self.w
        x = w * t - self.lag * s * s
        a = self.amp * (1 + self.expand * s * s)
        phi = a * np.cos(x) + self.mean
        phi1 = -a * w * np.sin(x)
        phi2 = -a * w * w * np.cos(x)
        v, d, dd = self.h(w * t)
        th = self.twist * s * v
        th1 = self.twist * s * w * d
        th2 = self.twist * s * w * w * dd
        return phi, phi1, phi2, th, th1, th2

    def kinematics(self, t, X, Y):
        """Position, velocity, acceleration (each shape (len(t), 3)) of material point (X, Y)."""
        phi, phi1, phi2, th, th1, th2 = self.angles(t, Y)
        ct, st = np.cos(th), np.sin(th)
        # twisted about the leading edge (flat frame)
        p = np.stack([X * ct, np.full_like(t, Y), -X * st], axis=1)
        p1 = np.stack([-X * st * th1, np.zeros_like(t), -X * ct * th1], axis=1)
        p2 = np.stack([-X * (ct * th1 ** 2 + st * th2), np.zeros_like(t),
                       -X * (-st * th1 ** 2 + ct * th2)], axis=1)
        c, s = np.cos(phi), np.sin(phi)

        def rot(q, cc, ss):
            # rotation about x: (x, y c - z s, y s + z c) with cc, ss possibly derivative rows
            return np.stack([q[:, 0], q[:, 1] * cc[0] + q[:, 2] * cc[1],
                             q[:, 1] * ss[0] + q[:, 2] * ss[1]], axis=1)

        def rot_d(q, cc, ss):
            # the same with the x row zero (derivatives of the rotation)
            out = rot(q, cc, ss)
            out[:, 0] = 0.0
            return out

        R0 = ((c, -s), (s, c))
        Rphi = ((-s, -c), (c, -s))  # dR/dphi
        Rphiphi = ((-c, s), (-s, -c))  # d2R/dphi2
        pos = rot(p, *R0)
        vel = rot_d(p, *Rphi) * phi1[:, None] + rot(p1, *R0)
        acc = (rot_d(p, *Rphi) * phi2[:, None] + rot_d(p, *Rphiphi) * (phi1 ** 2)[:, None]
               + 2 * rot_d(p1, *Rphi) * phi1[:, None] + rot(p2, *R0))
        return pos, vel, acc


RHO = 1.225
GF = 9.80665e-3  # N per gram-force


def trailing_edge_x(y, markers, outline):
    """X of the film polygon's trailing edge at span y (the outline's aft boundary)."""
    pts = [markers[m] for m in outline]
    xs = []
    for (x0, y0), (x1, y1) in zip(pts, pts[1:] + pts[:1]):
        if min(y0, y1) <= y <= max(y0, y1) and y1 != y0:
            xs.append(x0 + (x1 - x0) * (y - y0) / (y1 - y0))
    return min(xs)


def dickinson(a):
    ad = np.degrees(a)
    cl = 0.225 + 1.58 * np.sin(np.radians(2.13 * ad - 7.20))
    cd = 1.92 - 1.55 * np.cos(np.radians(2.04 * ad - 9.82))
    return cl, cd


def unit(v):
    """v over its length; zero where v is zero."""
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 0, n, 1.0)


def strip_frames(motion, t, y, dy=1e-6):
    """Span, chord and normal unit vectors (each (len(t), 3)) of the surface at the leading edge
    (0, y), from the positions' material derivatives by central differences."""
    dp_dy = (motion.kinematics(t, 0.0, y + dy)[0] - motion.kinematics(t, 0.0, y - dy)[0]) / (2 * dy)
    dp_dx = (motion.kinematics(t, dy, y)[0] - motion.kinematics(t, -dy, y)[0]) / (2 * dy)
    span = unit(dp_dy)
    chord = unit(dp_dx - span * np.sum(span * dp_dx, axis=1, keepdims=True))
    return span, chord, np.cross(chord, span)


def aero_forces(motion, t, markers, outline, scales=(1.0, 1.0, 1.0), n_gauss=12, dt=1e-6):
    """Translational, rotational and added-mass force on the left wing at times t (module
    docstring), each (len(t), 3), N."""
    le_y = sorted({markers[m][1] for m in markers if m.startswith("L")})
    xs, ws = gauss(n_gauss)
    parts = [np.zeros((len(t), 3)) for _ in range(3)]
    for y0, y1 in zip(le_y[:-1], le_y[1:]):
        for x, w in zip(xs, ws):
            y = y0 + x * (y1 - y0)
            dy = w * (y1 - y0)
            x_te = trailing_edge_x(y, markers, outline)
            c = -x_te
            span, chord, normal = strip_frames(motion, t, y)
            v_le = motion.kinematics(t, 0.0, y)[1]
            u = -v_le
            u = u - span * np.sum(span * u, axis=1, keepdims=True)
            speed = np.linalg.norm(u, axis=1)
            e_u = unit(u)
            alpha = np.arccos(np.clip(np.abs(np.sum(e_u * chord, axis=1)), 0, 1))
            cl, cd = dickinson(alpha)
            crossing = np.sign(np.sum(u * normal, axis=1))
            n_s = normal * crossing[:, None]
            e_l = unit(n_s - e_u * np.sum(n_s * e_u, axis=1, keepdims=True))
            q = 0.5 * RHO * speed ** 2 * c * dy
            parts[0] += q[:, None] * (cl[:, None] * e_l + cd[:, None] * e_u)
            # pitch rate about the span: the chord direction's rotation
            _, ch_p, _ = strip_frames(motion, t + dt, y)
            _, ch_m, _ = strip_frames(motion, t - dt, y)
            chord_rate = (ch_p - ch_m) / (2 * dt)
            rate = np.sum(np.cross(chord, chord_rate) * span, axis=1)
            parts[1] -= (np.pi * 0.75 * RHO * speed * c * c * dy * rate)[:, None] * normal
            # added mass on the rate of the mid-chord's normal velocity
            def vn(tt):
                _, _, nn = strip_frames(motion, tt, y)
                v = motion.kinematics(tt, 0.5 * x_te, y)[1]
                return np.sum(v * nn, axis=1)
            rate_vn = (vn(t + dt) - vn(t - dt)) / (2 * dt)
            parts[2] -= (RHO * np.pi * c * c / 4 * dy * rate_vn)[:, None] * normal
    return [s * p for s, p in zip(scales, parts)]


def butterworth_causal(x, rate_hz, cutoff_hz, order):
    """x through a digital Butterworth low-pass, forward only: the analogue prototype's poles
    on the unit circle, pre-warped to the cut-off, mapped by the bilinear transform, run as
    second-order (and one first-order) sections in direct form II transposed."""
    wa = 2 * rate_hz * np.tan(np.pi * cutoff_hz / rate_hz)
    k = 2 * rate_hz
    y = np.asarray(x, dtype=float).copy()
    poles = [wa * np.exp(1j * np.pi * (2 * m + order + 1) / (2 * order)) for m in range(order)]
    upper = [p for p in poles if p.imag > 1e-12 * wa]
    real = [p.real for p in poles if abs(p.imag) <= 1e-12 * wa]
    sections = []
    for p in upper:
        # H(s) = |p|^2 / (s^2 - 2 Re p s + |p|^2), s = k (z - 1) / (z + 1)
        a2, a1, a0 = 1.0, -2 * p.real, abs(p) ** 2
        d = a2 * k * k + a1 * k + a0
        b = np.array([a0, 2 * a0, a0]) / d
        a = np.array([1.0, (2 * a0 - 2 * a2 * k * k) / d, (a2 * k * k - a1 * k + a0) / d])
        sections.append((b, a))
    for p in real:
        # H(s) = -p / (s - p)
        d = k - p
        b = np.array([-p, -p, 0.0]) / d
        a = np.array([1.0, (-p - k) / d, 0.0])
        sections.append((b, a))
    for b, a in sections:
        out = np.empty_like(y)
        s1 = s2 = 0.0
        for i, v in enumerate(y):
            o = b[0] * v + s1
            s1 = b[1] * v - a[1] * o + s2
            s2 = b[2] * v - a[2] * o
            out[i] = o
        y = out
    return y


def gauss(n):
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (x + 1), 0.5 * w


def film_points(markers, outline, n=16):
    """Quadrature points (X, Y) and weights (areas) of the film polygon: a fan from the first
    outline marker, each triangle by the Duffy map of the square (n x n Gauss-Legendre)."""
    pts = [np.array(markers[m]) for m in outline]
    xs, ws = gauss(n)
    out_p, out_w = [], []
    for i in range(1, len(pts) - 1):
        a, b, c = pts[0], pts[i], pts[i + 1]
        area2 = abs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
        for u, wu in zip(xs, ws):
            for v, wv in zip(xs, ws):
                # Duffy: (u, v) in the square -> (u, u v) barycentric-like in the triangle
                p = a + u * (b - a) + u * v * (c - b)
                out_p.append(p)
                out_w.append(wu * wv * u * area2)
    return np.array(out_p), np.array(out_w)


def rod_points(markers, names, n=8):
    xs, ws = gauss(n)
    out_p, out_w = [], []
    for m0, m1 in zip(names[:-1], names[1:]):
        a, b = np.array(markers[m0]), np.array(markers[m1])
        length = np.linalg.norm(b - a)
        for x, w in zip(xs, ws):
            out_p.append(a + x * (b - a))
            out_w.append(w * length)
    return np.array(out_p), np.array(out_w)


def part_force(motion, t, pts, masses):
    f = np.zeros((len(t), 3))
    for (X, Y), m in zip(pts, masses):
        f -= m * motion.kinematics(t, X, Y)[2]
    return f


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--cycles", type=float, default=3.0)
    ap.add_argument("--rate-hz", type=float, default=200.0)
    ap.add_argument("--freq-hz", type=float, default=6.0)
    ap.add_argument("--amplitude-deg", type=float, default=30.0)
    ap.add_argument("--mean-deg", type=float, default=5.0)
    ap.add_argument("--twist-deg", type=float, default=12.0)
    ap.add_argument("--lag-rad", type=float, default=0.35)
    ap.add_argument("--expand", type=float, default=0.12)
    ap.add_argument("--noise-mm", type=float, default=0.23)
    ap.add_argument("--flap-noise-deg", type=float, default=0.1)
    ap.add_argument("--dropout", type=float, default=0.0)
    ap.add_argument("--glue", type=float, default=1.25)
    ap.add_argument("--film-density", type=float, default=0.035, help="kg/m^2")
    ap.add_argument("--start-s", type=float, default=0.0123,
                    help="the record starts this long after a flap maximum")
    ap.add_argument("--rigid", action="store_true", help="no twist, lag or expansion")
    ap.add_argument("--load-cell-hz", type=float, default=1000.0)
    ap.add_argument("--load-cell-noise-gf", type=float, default=2.0)
    ap.add_argument("--lowpass-hz", type=float, default=30.0)
    ap.add_argument("--lowpass-order", type=int, default=2)
    # hidden physics for the load cell's diagnosis (in truth.csv and the load cell alike)
    ap.add_argument("--hidden-translational-scale", type=float, default=1.0,
                    help="the true translational force over the quasi-steady one")
    ap.add_argument("--hidden-added-mass-scale", type=float, default=1.0,
                    help="the true added mass over the flat plate's")
    ap.add_argument("--clock-offset-s", type=float, default=0.0,
                    help="the load cell stamps its samples this much late against the markers")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rng = np.random.default_rng(a.seed)
    motion = Motion(a)
    markers, rods, outline = layout()
    names = list(markers)

    # the tracks
    n = int(round(a.cycles * a.rate_hz / a.freq_hz))
    t = a.start_s + np.arange(n) / a.rate_hz
    header = ["t [s]", "flap [deg]"] + [f"{m}_{c} [mm]" for m in names for c in "xyz"]
    rows = np.zeros((n, len(header)))
    rows[:, 0] = t - t[0]
    flap = motion.angles(t, 0.0)[0]
    rows[:, 1] = np.degrees(flap) + rng.normal(0, a.flap_noise_deg, n)
    for j, m in enumerate(names):
        pos = motion.kinematics(t, *markers[m])[0] * 1e3
        rows[:, 2 + 3 * j: 5 + 3 * j] = pos + rng.normal(0, a.noise_mm, pos.shape)
    lost = rng.random((n, len(names))) < a.dropout
    with open(os.path.join(a.out, "markers.csv"), "w") as f:
        f.write(",".join(header) + "\n")
        for i in range(n):
            cells = [f"{rows[i, 0]:.6f}", f"{rows[i, 1]:.4f}"]
            for j in range(len(names)):
                cells += ([""] * 3 if lost[i, j]
                          else [f"{rows[i, 2 + 3 * j + c]:.3f}" for c in range(3)])
            f.write(",".join(cells) + "\n")

    # the mass model and its exact inertial force, over one cycle from the flap maximum
    fp, fw = film_points(markers, outline)
    film_mass = fw * a.film_density
    parts = [("film", fp, film_mass)]
    rod_nominal = 0.0
    for name, ms, lam in rods:
        rp, rw = rod_points(markers, ms)
        rod_nominal += rw.sum() * lam
        parts.append((name, rp, rw * lam * a.glue))
    weighed = sum(m.sum() for _, _, m in parts)
    samples = 500
    # t = 0 is a maximum of the root's flap angle (phi(t, 0) = A cos(w t) + mean)
    phase = np.arange(samples) / samples
    tt = phase / a.freq_hz
    forces = [part_force(motion, tt, p, m) for _, p, m in parts]
    total = sum(forces)
    cols = ["phase [1]"] + [f"{name}_{c} [N]" for name, _, _ in parts for c in "xyz"]
    cols += ["wing_x [N]", "wing_y [N]", "wing_z [N]", "both_wings_thrust [N]",
             "both_wings_lift [N]"]
    scales = (a.hidden_translational_scale, 1.0, a.hidden_added_mass_scale)
    aero = aero_forces(motion, tt, markers, outline, scales)
    aero_total = sum(aero)
    aero_names = ["translational", "rotational", "added_mass", "aero"]
    cols += [f"{name}_{c} [N]" for name in aero_names for c in "xyz"]
    cols += ["both_wings_aero_thrust [N]", "both_wings_aero_lift [N]"]
    data = np.column_stack([phase] + forces + [total, 2 * total[:, 0], 2 * total[:, 2]]
                           + aero + [aero_total, 2 * aero_total[:, 0], 2 * aero_total[:, 2]])
    np.savetxt(os.path.join(a.out, "truth.csv"), data, delimiter=",", header=",".join(cols),
               comments="", fmt="%.9e")

    with open(os.path.join(a.out, "wing.toml"), "w") as f:
        f.write("# Written by tools/dove_markers.py: a synthetic Dove-like left wing.\n")
        f.write('name = "synthetic_dove_wing"\n')
        f.write("hinge_m = [0.0, 0.0, 0.0]\n")
        f.write(f"weighed_mass_kg = {weighed:.9e}\n\n[markers]\n")
        for role, prefix in (("leading_edge", "L"), ("trailing_edge", "T"), ("crossings", "C")):
            f.write(f"{role} = [" + ", ".join(f'"{m}"' for m in names if m[0] == prefix) + "]\n")
        f.write("\n[film]\noutline = [" + ", ".join(f'"{m}"' for m in outline) + "]\n")
        f.write(f"surface_density_kg_m2 = {a.film_density}\n")
        for name, ms, lam in rods:
            f.write(f'\n[[rod]]\nname = "{name}"\nmarkers = [' + ", ".join(f'"{m}"' for m in ms)
                    + f"]\nlinear_density_kg_m = {lam}\n")
        f.write(f"\n[rig]\nlowpass_hz = {a.lowpass_hz}\nlowpass_order = {a.lowpass_order}\n"
                'lowpass_phase = "causal"\n')

    # the load cell: both wings' aerodynamic and inertial force through the causal filter,
    # run from five cycles before the record so that its start-up has died away
    lead = 5.0 / a.freq_hz
    n_cell = int(round((lead + n / a.rate_hz) * a.load_cell_hz))
    tc = a.start_s - lead + np.arange(n_cell) / a.load_cell_hz
    cell = sum(part_force(motion, tc, p, m) for _, p, m in parts)
    cell = 2 * (cell + sum(aero_forces(motion, tc, markers, outline, scales)))
    keep = tc >= a.start_s
    with open(os.path.join(a.out, "load_cell.csv"), "w") as f:
        f.write("t [s],lift [N],thrust [N]\n")
        channels = []
        for k in (2, 0):
            filtered = butterworth_causal(cell[:, k], a.load_cell_hz, a.lowpass_hz,
                                          a.lowpass_order)[keep]
            channels.append(filtered + rng.normal(0, a.load_cell_noise_gf * GF, keep.sum()))
        for ti, lift, thrust in zip(tc[keep] - a.start_s + a.clock_offset_s, *channels):
            f.write(f"{ti:.6f},{lift:.6e},{thrust:.6e}\n")
    with open(os.path.join(a.out, "truth.json"), "w") as f:
        json.dump({"weighed_mass_kg": weighed, "film_mass_kg": film_mass.sum(),
                   "rod_nominal_mass_kg": rod_nominal, "glue": a.glue,
                   "parts": {name: m.sum() for name, _, m in parts},
                   "aero_mean_thrust_both_wings_gf": 2 * aero_total[:, 0].mean() / GF,
                   "aero_lift_peak_both_wings_gf": 2 * np.abs(aero_total[:, 2]).max() / GF,
                   "args": vars(a)}, f, indent=1)


if __name__ == "__main__":
    main()
