#!/usr/bin/env python3
"""Synthetic tethered-butterfly measurements, written independently of flapsim.

Nothing here is taken from flapsim's code: the physics is written again from the seed's
equations and the conventions flapsim documents (README "Frames and signs"), with numpy.
flapsim's tests use it as data nobody fitted flapsim to (issue 19): the floor that
`flapsim compare` predicts is checked against the error the true model actually leaves.

The rig (defaults: seed 000's balance, 1 m/s, 6 Hz, thorax at 31 deg):
- a butterfly on a balance, thorax held at `theta_t`; two trapezoid wings, mirror images,
  each on a flap (beta), lead-lag (eta) and feather (theta) hinge at its root;
- wing angles beta = b0 + A_b a_b(t) cos(wt), eta = A_e sin(wt), theta = -A_t a_t(t) sin(wt),
  where a(t) = 1 + variation * (drawn per wingbeat, blended by a quintic smoothstep) is the
  wingbeat-to-wingbeat variation of the amplitude (C2 in time, so accelerations stay smooth);
- aerodynamics: Senda et al.'s simple method (seed 000, Eq. 2), per spanwise strip of the wing
  (80 strips), the normal force 1/2 rho C_n v_z |v_z| dS along the wing's normal, v_z the
  normal component of the air's velocity relative to the strip's mid-chord point;
- inertia: each wing's mass spread uniformly over its planform as 80 x 8 point masses, whose
  accelerations are central differences of their positions (not flapsim's analytic inverse
  dynamics); the balance reads the air's force minus the rate of change of the animal's
  momentum, tared at rest in the t = 0 posture (so gravity enters only through the wings'
  moment as they move);
- the balance: y'' + 2 zeta w y' + w^2 y = w^2 F integrated by fourth-order Runge-Kutta on the
  continuous force (4 kHz), read at 1 kHz; Gaussian force noise of `force_noise` times each
  channel's RMS; kinematics at 125 frames/s with Gaussian marker noise on every angle.

Frames and signs (flapsim's README): world X forward, Y to the animal's left, Z up; the air
moves along -X; theta_t nose up about -Y; beta tip up about +X; eta tip forward about -Z
(after flapping); theta leading edge up about -Y (after flapping and lead-lag); the wing frame
has x towards the leading edge and y from root to tip, the feathering axis at x = 0. Lift is
the balance force along +Z, drag along the air's motion (-X), the moment nose up about the
tether point.

Writes kinematics.csv, forces.csv, measurement.toml (the sidecar), scene.toml (the same rig as a
flapsim scene: the true model) and truth.json (the rig's parameters and the noise-free channels'
RMS). Usage: tools/tethered_rig.py --out DIR [--seed N] [--marker-noise-deg 0.5]
[--force-noise 0.02] [--variation 0.03] [--wingbeats 8] [--c-n 2.2]; hidden physics the scene
lacks: [--added-mass A] [--damming A] [--skin-friction C_f] [--rotational A] (see Rig.hidden_force),
[--inflow G] [--inflow-lag L] (see Rig.prepare_inflow), [--delayed-normal-force D] (see
Rig.normal_force; not in flapsim's library); in other forms than the library's (issue 37, see
Rig.other_forms, Rig.prepare_inflow, Rig.normal_force): [--added-mass-wing-frame A]
[--damming-squeeze A] [--inflow-window G] [--stall-speed-m-s V] (not in the library); the weight
removed pose by pose [--weight-removed pose] [--declare-weight-removed]; a clock offset
[--time-offset-s T]; a feathering marker offset [--feathering-marker-offset-deg D]; a balance
whose moment is about another point than the tether's [--moment-reference-m X Z]
[--declare-moment-reference]; a wrong scene [--scene-c-n C] [--scene-wing-mass-kg M].

`--aero lattice` replaces the simple method with a vortex-ring lattice (tools/rig_lattice.py,
its own module: both wings, prescribed wakes, [--strips 10] [--chordwise 1]
[--steps-per-wingbeat 40] [--core-radius-m 1e-3] [--max-wake-rows 40]); the scene it writes is
then flapsim's vortex method with the same settings, it also writes lattice_loads.csv (the air's
loads at its steps), and it can hide [--camber h] [--incidence-deg a] [--twist-amp-deg A
--twist-phase p --twist-mean-deg m] [--lev k]. The strip hidden forces (added mass, damming, skin
friction, rotational) add to the lattice's; the inflow, the delayed normal force and a wrong C_n
are the simple method's and are refused with it.
"""

import argparse
import json
import os

import numpy as np

RHO = 1.225
G = 9.80665


def rot_x(a):
    c, s = np.cos(a), np.sin(a)
    z, o = np.zeros_like(a), np.ones_like(a)
    return np.stack([np.stack([o, z, z], -1), np.stack([z, c, -s], -1), np.stack([z, s, c], -1)], -2)


def rot_y(a):
    c, s = np.cos(a), np.sin(a)
    z, o = np.zeros_like(a), np.ones_like(a)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2)


def rot_z(a):
    c, s = np.cos(a), np.sin(a)
    z, o = np.zeros_like(a), np.ones_like(a)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2)


class Rig:
    def __init__(self, args):
        self.a = args
        self.f = args.frequency_hz
        self.w = 2 * np.pi * self.f
        self.theta_t = np.radians(args.thorax_deg)
        self.root = np.array([0.0, 4e-3, 0.0])
        self.span = 0.049
        # trapezoid: leading edge from x = 8 mm (root) to 2 mm (tip), chord 32 mm to 16 mm
        self.le = lambda y: 8e-3 - 6e-3 * y / self.span
        self.chord = lambda y: 32e-3 - 16e-3 * y / self.span
        self.area = self.span * (32e-3 + 16e-3) / 2
        self.wing_mass = args.wing_mass_kg
        rng = np.random.default_rng(args.seed)
        beats = int(np.ceil(args.wingbeats)) + 2
        self.scale_beta = 1 + args.variation * rng.standard_normal(beats)
        self.scale_theta = 1 + args.variation * rng.standard_normal(beats)
        self.rng = rng
        # strips (aerodynamics) and point masses (inertia), left wing frame
        n_s, n_c = 80, 8
        y = (np.arange(n_s) + 0.5) * self.span / n_s
        dy = self.span / n_s
        c = self.chord(y)
        self.strip_point = np.stack([self.le(y) - c / 2, y, 0 * y], -1)
        self.strip_area = c * dy
        frac = (np.arange(n_c) + 0.5) / n_c
        xs = self.le(y)[:, None] - frac[None, :] * c[:, None]
        ys = np.repeat(y[:, None], n_c, 1)
        self.mass_point = np.stack([xs, ys, 0 * xs], -1).reshape(-1, 3)
        self.mass = (self.wing_mass * (c[:, None] * dy / n_c) / self.area).repeat(n_c, 1).reshape(-1)

    def amplitude(self, scales, t):
        """1 + variation, blended between wingbeats by a quintic smoothstep (C2)."""
        p = t * self.f
        k = np.floor(p).astype(int)
        u = p - k
        b = u ** 3 * (10 - 15 * u + 6 * u ** 2)
        return scales[k] * (1 - b) + scales[k + 1] * b

    def angles(self, t):
        a = self.a
        wt = self.w * t
        beta = np.radians(a.beta_mean_deg) + np.radians(a.beta_amp_deg) * self.amplitude(self.scale_beta, t) * np.cos(wt)
        eta = np.radians(a.eta_amp_deg) * np.sin(wt)
        theta = -np.radians(a.theta_amp_deg) * self.amplitude(self.scale_theta, t) * np.sin(wt)
        return beta, eta, theta

    def rotation(self, t):
        beta, eta, theta = self.angles(t)
        thorax = rot_y(np.full_like(t, -self.theta_t))
        return thorax @ rot_x(beta) @ rot_z(-eta) @ rot_y(-theta), thorax

    def positions(self, t, points):
        """World positions (times x points x 3) of left-wing points."""
        r, thorax = self.rotation(t)
        root = np.einsum("tij,j->ti", thorax, self.root)
        return root[:, None, :] + np.einsum("tij,pj->tpi", r, points)

    def hidden_force(self, t, p, v, r, air):
        """The hidden effects' forces on the left wing's strips (times x strips x 3), world frame.

        - added mass (`--added-mass A`): a flat plate's added mass per unit span, rho pi c^2 / 4
          (Newman 1977, Marine Hydrodynamics, section 4.13), against the normal acceleration of
          the strip's mid-chord point (central differences): -A rho pi c^2/4 dy (a . n) n;
        - damming (`--damming A`): the air between the closing wings, V = sum A_j g_j with the gap
          g_j = 2 |y_j| to the mirror image, leaves at Q = -dV/dt through the open edges
          (area sum dy max(g_j, 1 mm)), three quarters through the trailing edge; the jets'
          momentum fluxes give A rho Q^2 (f^2 - (1 - f)^2) / A_e along the chord towards the
          leading edge, shared by the closing strips in proportion to their part of Q, half on
          each wing (Senda et al.'s mechanism, seed 000 section 4, as flapsim's README states it);
        - skin friction (`--skin-friction C_f`): laminar friction on both sides of each strip,
          rho C_f |u_t| u_t dS along the air's velocity u_t in the wing's plane (Blasius's flat
          plate, C_f = 1.328 / sqrt(Re) per side; flapsim's default is 0.02);
        - rotational force (`--rotational A`): the circulation of a wing pitching while it
          translates, A C_rot rho |u| c^2 omega dy along -n, with C_rot = pi (3/4 - x0/c) for the
          feathering axis x0 behind the leading edge, u the air's velocity in the plane normal to
          the span and omega the wing's rate about its span (Sane & Dickinson 2002, J. Exp. Biol.
          205:1087).
        """
        a = self.a
        out = np.zeros_like(p)
        n = r[:, :, 2]
        c = self.chord(self.strip_point[:, 1])
        dy = self.span / len(c)
        if a.added_mass:
            h = 1e-4
            acc = (self.positions(t + h, self.strip_point) - 2 * p + self.positions(t - h, self.strip_point)) / h ** 2
            a_n = np.einsum("tpi,ti->tp", acc, n)
            m_a = RHO * np.pi * c ** 2 / 4 * dy
            out += -a.added_mass * (m_a[None, :] * a_n)[:, :, None] * n[:, None, :]
        if a.damming:
            y = p[:, :, 1]
            gap = 2 * np.abs(y)
            closing = -self.strip_area[None, :] * 2 * v[:, :, 1] * np.sign(y)
            q = closing.sum(1)
            share = np.where(closing > 0, closing, 0.0)
            exit_area = (dy * np.maximum(gap, 1e-3)).sum(1)
            f = 0.75
            force = np.where(q > 0, a.damming * RHO * q ** 2 * (f * f - (1 - f) ** 2) / exit_area, 0.0)
            part = 0.5 * force[:, None] * share / np.maximum(share.sum(1), 1e-300)[:, None]
            out += part[:, :, None] * r[:, None, :, 0]
        if a.skin_friction:
            u = air[None, None, :] - v
            u_t = u - np.einsum("tpi,ti->tp", u, n)[:, :, None] * n[:, None, :]
            speed_t = np.linalg.norm(u_t, axis=-1)
            out += (RHO * a.skin_friction * speed_t * self.strip_area[None, :])[:, :, None] * u_t
        if a.rotational:
            h = 1e-6
            r_plus, _ = self.rotation(t + h)
            r_minus, _ = self.rotation(t - h)
            w_skew = np.einsum("tij,tkj->tik", (r_plus - r_minus) / (2 * h), r)
            omega = np.stack([w_skew[:, 2, 1], w_skew[:, 0, 2], w_skew[:, 1, 0]], -1)
            span = r[:, :, 1]
            rate = np.einsum("ti,ti->t", omega, span)
            u = air[None, None, :] - v
            u_perp = u - np.einsum("tpi,ti->tp", u, span)[:, :, None] * span[:, None, :]
            speed = np.linalg.norm(u_perp, axis=-1)
            x0 = self.le(self.strip_point[:, 1]) / c
            c_rot = np.pi * (0.75 - x0)
            f_rot = -a.rotational * c_rot[None, :] * RHO * speed * c[None, :] ** 2 * rate[:, None] * dy
            out += f_rot[:, :, None] * n[:, None, :]
        return out + self.other_forms(t, p, v, r)

    def other_forms(self, t, p, v, r):
        """Hidden mechanisms in forms other than flapsim's library (issue 37), left-wing strips.

        - added mass in the wing's frame (`--added-mass-wing-frame A`): Sane & Dickinson 2001
          (J. Exp. Biol. 204:2607, their added-mass term) write the normal force per unit span as
          rho pi c^2 / 4 times the rate of change of the normal velocity as the wing sees it,
          d(v . n)/dt = a . n + v . dn/dt, at the strip's mid-chord point: the rotation of the
          normal adds the term v . dn/dt that the inertial-frame form a . n lacks;
        - squeeze-film damming (`--damming-squeeze A`): the closing wings' gap g = 2 |y| drives
          the air out along the chord at u = (c / 2) |dg/dt| / g (continuity across the gap), and
          Bernoulli's p = rho u^2 / 2 pushes the wings apart along their normal while the gap
          closes (Lighthill 1973, J. Fluid Mech. 60:1, the clap's squeeze estimate; g >= 2 mm),
          times A; flapsim's damming is a chordwise jet's momentum, this a normal pressure.
        """
        a = self.a
        out = np.zeros_like(p)
        n = r[:, :, 2]
        c = self.chord(self.strip_point[:, 1])
        dy = self.span / len(c)
        if a.added_mass_wing_frame:
            h = 1e-4

            def normal_speed(ts):
                hv = 1e-6
                vv = (self.positions(ts + hv, self.strip_point) - self.positions(ts - hv, self.strip_point)) / (2 * hv)
                return np.einsum("tpi,ti->tp", vv, self.rotation(ts)[0][:, :, 2])

            dvn = (normal_speed(t + h) - normal_speed(t - h)) / (2 * h)
            m_a = RHO * np.pi * c ** 2 / 4 * dy
            out += -a.added_mass_wing_frame * (m_a[None, :] * dvn)[:, :, None] * n[:, None, :]
        if a.damming_squeeze:
            y = p[:, :, 1]
            gap = np.maximum(2 * np.abs(y), 2e-3)
            closing_rate = -2 * v[:, :, 1] * np.sign(y)
            u = 0.5 * c[None, :] * np.maximum(closing_rate, 0.0) / gap
            press = a.damming_squeeze * 0.5 * RHO * u ** 2
            # apart: along the normal's side facing away from the mirror plane (y > 0 side)
            side = np.sign(n[:, 1])[:, None]
            out += (press * self.strip_area[None, :] * side)[:, :, None] * n[:, None, :]
        return out

    def prepare_inflow(self, duration):
        """The induced inflow (`--inflow G`, `--inflow-lag L`) on the 4 kHz grid.

        The wings push the air through a disc, the circle through the wing tips (radius R =
        root offset + span, area pi R^2); the air's induced velocity w at the wings obeys the
        momentum balance of the disc with the apparent mass of an impermeable disc,
        L 8/3 rho R^3 dw/dt = -G F - 2 rho A |V + w| w (Tuckerman 1925; Pitt & Peters 1981,
        Vertica 5:21, uniform mode; steady: Glauert's w = G F / (2 rho A |V + w|)), where F is
        both wings' normal force (the simple method's, seeing V + w) and V the wind. Integrated
        by Heun's method from w = 0 at t = 0.
        """
        a = self.a
        fine = 4000
        t = np.arange(int(round(duration * fine)) + 2) / fine
        w = np.zeros((len(t), 3))
        if a.inflow:
            radius = self.root[1] + self.span
            disc = np.pi * radius ** 2
            m_a = a.inflow_lag * 8 / 3 * RHO * radius ** 3
            air = np.array([-a.speed_m_s, 0.0, 0.0])
            p = self.positions(t, self.strip_point)
            h = 1e-6
            v = (self.positions(t + h, self.strip_point) - self.positions(t - h, self.strip_point)) / (2 * h)
            n = self.rotation(t)[0][:, :, 2]

            def rate(k, wk):
                v_z = ((air + wk)[None, :] - v[k]) @ n[k]
                f_left = (0.5 * RHO * a.c_n * v_z * np.abs(v_z) * self.strip_area).sum() * n[k]
                f = np.array([2 * f_left[0], 0.0, 2 * f_left[2]])
                return (-a.inflow * f - 2 * RHO * disc * np.linalg.norm(air + wk) * wk) / m_a

            dt = 1 / fine
            for k in range(len(t) - 1):
                k1 = rate(k, w[k])
                k2 = rate(k + 1, w[k] + dt * k1)
                w[k + 1] = w[k] + 0.5 * dt * (k1 + k2)
        if a.inflow_window:
            # a downwash that follows the normal force's mean over the last half wingbeat (the
            # vortices shed during the last half-stroke, as a transport delay; steady: Glauert's
            # momentum balance w = G F / (2 rho A |V|)), a form other than the first-order lag
            radius = self.root[1] + self.span
            disc = np.pi * radius ** 2
            air = np.array([-a.speed_m_s, 0.0, 0.0])
            p = self.positions(t, self.strip_point)
            h = 1e-6
            v = (self.positions(t + h, self.strip_point) - self.positions(t - h, self.strip_point)) / (2 * h)
            n = self.rotation(t)[0][:, :, 2]
            v_z = np.einsum("tpi,ti->tp", air[None, None, :] - v, n)
            f_left = (0.5 * RHO * a.c_n * v_z * np.abs(v_z) * self.strip_area[None, :]).sum(1)[:, None] * n
            f = np.stack([2 * f_left[:, 0], 0 * t, 2 * f_left[:, 2]], -1)
            k = max(1, int(round(fine / (2 * a.frequency_hz))))
            csum = np.concatenate([np.zeros((1, 3)), np.cumsum(f, 0)])
            idx = np.arange(len(t))
            lo = np.maximum(idx + 1 - k, 0)
            mean = (csum[idx + 1] - csum[lo]) / (idx + 1 - lo)[:, None]
            w = w - a.inflow_window * mean / (2 * RHO * disc * max(a.speed_m_s, 0.1))
        self.inflow_t, self.inflow_w = t, w

    def prepare_lattice(self, duration):
        """The vortex lattice's loads (`--aero lattice`, tools/rig_lattice.py) at its own steps,
        a few steps beyond the record so that the interpolation has neighbours at its end."""
        if self.a.aero != "lattice":
            return
        from rig_lattice import LatticeAero

        dt = 1.0 / (self.f * self.a.steps_per_wingbeat)
        t, fx, fz, m = LatticeAero(self, self.a, RHO).run(duration + 3 * dt, dt)
        self.lattice_t, self.lattice_f = t, np.stack([fx, fz, m])

    def induced(self, t):
        """The induced inflow at times t (times x 3), linear between the 4 kHz grid's points."""
        if not (self.a.inflow or self.a.inflow_window):
            return np.zeros((len(t), 3))
        return np.stack([np.interp(t, self.inflow_t, self.inflow_w[:, i]) for i in range(3)], -1)

    def normal_force(self, t, air):
        """The simple method's normal force on the left wing's strips (times x strips x 3).

        With `--delayed-normal-force D` the force is the one of D wingbeats earlier: the
        wing's kinematics at t - D / f, along the normal of then (a circulation that builds
        with a delay; not a mechanism of flapsim's library).
        """
        t_seen = t - self.a.delayed_normal_force / self.f
        h_v = 1e-6
        v = (self.positions(t_seen + h_v, self.strip_point) - self.positions(t_seen - h_v, self.strip_point)) / (2 * h_v)
        n = self.rotation(t_seen)[0][:, :, 2]
        v_z = np.einsum("tpi,ti->tp", (air[None, :] + self.induced(t_seen))[:, None, :] - v, n)
        f_n = 0.5 * RHO * self.a.c_n * v_z * np.abs(v_z) * self.strip_area[None, :]
        if self.a.stall_speed_m_s:
            # a normal force that saturates at high normal speed (the measured normal-force
            # coefficient levelling off past stall, Dickinson et al. 1999, Science 284:1954,
            # their Fig. 3: not a mechanism of flapsim's library)
            f_n = f_n / (1 + (v_z / self.a.stall_speed_m_s) ** 2)
        return f_n[:, :, None] * n[:, None, :]

    def balance_force(self, t):
        """The tared balance's lift, drag and moment of the true physics at times t (no instrument)."""
        h_v, h_a = 1e-6, 1e-4
        p = self.positions(t, self.strip_point)
        v = (self.positions(t + h_v, self.strip_point) - self.positions(t - h_v, self.strip_point)) / (2 * h_v)
        r, _ = self.rotation(t)
        air = np.array([-self.a.speed_m_s, 0.0, 0.0])
        f = self.hidden_force(t, p, v, r, air)
        if self.a.aero == "simple":
            f = f + self.normal_force(t, air)
        # both wings: the mirror image doubles X and Z forces and the pitching moment
        fx, fz = 2 * f[:, :, 0].sum(1), 2 * f[:, :, 2].sum(1)
        m_aero = 2 * (p[:, :, 0] * f[:, :, 2] - p[:, :, 2] * f[:, :, 0]).sum(1)
        if self.a.aero == "lattice":
            # both wings' lattice loads, already summed, between its steps
            fx = fx + cubic(t, self.lattice_t, self.lattice_f[0])
            fz = fz + cubic(t, self.lattice_t, self.lattice_f[1])
            m_aero = m_aero + cubic(t, self.lattice_t, self.lattice_f[2])
        q = self.positions(t, self.mass_point)
        acc = (self.positions(t + h_a, self.mass_point) - 2 * q + self.positions(t - h_a, self.mass_point)) / h_a ** 2
        ix = 2 * (self.mass[None, :] * acc[:, :, 0]).sum(1)
        iz = 2 * (self.mass[None, :] * acc[:, :, 2]).sum(1)
        m_inertia = 2 * (self.mass[None, :] * (q[:, :, 0] * acc[:, :, 2] - q[:, :, 2] * acc[:, :, 0])).sum(1)
        q0 = self.positions(np.zeros(1), self.mass_point)[0]
        m_gravity = 2 * (self.mass[None, :] * (-G) * (q[:, :, 0] - q0[None, :, 0])).sum(1)
        if self.a.weight_removed == "pose":
            # the weight removed pose by pose (a still sweep of the wing subtracted), not tared
            # once at t = 0: the wings' weight leaves no moment
            m_gravity = 0 * m_gravity
        lift = fz - iz
        drag = -(fx - ix)
        moment = m_aero - m_inertia + m_gravity
        # the balance's moment about its own reference q (x forward, z up, from the tether
        # point o) instead of o: M_q = sum (r - q) x F = M_o - q_x F_z + q_z F_x, F the force
        # the balance carries (lift along +Z, the air's drag along -X)
        qx, qz = self.a.moment_reference_m
        moment = moment - qx * lift + qz * (fx - ix)
        return np.stack([lift, drag, moment], -1)

    def balance_reading(self, duration):
        """The balance's response at 1 kHz to the force on a 4 kHz grid (RK4 on y'' + 2 z w y' + w^2 y = w^2 F)."""
        fine = 4000
        t = np.arange(int(round(duration * fine)) + 1) / fine
        force = np.concatenate([self.balance_force(chunk) for chunk in np.array_split(t, max(1, len(t) // 2000))])
        if self.a.balance_hz <= 0:
            return t[::4], force[::4]
        wn, z = 2 * np.pi * self.a.balance_hz, self.a.balance_damping
        dt = 2 / fine

        def rhs(state, f):
            y, yd = state
            return np.stack([yd, wn * wn * (f - y) - 2 * z * wn * yd])

        state = np.stack([force[0], np.zeros(3)])
        out = [state[0].copy()]
        for k in range(0, len(t) - 2, 2):
            f0, f1, f2 = force[k], force[k + 1], force[k + 2]
            k1 = rhs(state, f0)
            k2 = rhs(state + 0.5 * dt * k1, f1)
            k3 = rhs(state + 0.5 * dt * k2, f1)
            k4 = rhs(state + dt * k3, f2)
            state = state + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            out.append(state[0].copy())
        reading = np.array(out)
        return t[::2][: len(reading)][::2], reading[::2]


def cubic(t, ts, ys):
    """Catmull-Rom cubic through the uniformly spaced samples (ts, ys) at times t."""
    dt = ts[1] - ts[0]
    u = np.clip(t / dt, 0, len(ts) - 1 - 1e-9)
    k = np.floor(u).astype(int)
    s = u - k
    y0 = ys[np.maximum(k - 1, 0)]
    y1, y2 = ys[k], ys[np.minimum(k + 1, len(ys) - 1)]
    y3 = ys[np.minimum(k + 2, len(ys) - 1)]
    return y1 + 0.5 * s * (y2 - y0 + s * (2 * y0 - 5 * y1 + 4 * y2 - y3 + s * (3 * (y1 - y2) + y3 - y0)))


def aero_text(a):
    """The scene's aerodynamics: the simple method's, or the vortex lattice's settings."""
    if a.aero == "simple":
        return f"""[aero]
model = "simple"
c_n = {a.c_n if a.scene_c_n is None else a.scene_c_n!r}
k = 0.0

[aero.effects]
added_mass = false
"""
    return f"""[aero]
model = "vortex"

[aero.vortex]
wake = "prescribed"
core_model = "lamb_oseen"
wake_core_radius_m = {a.core_radius_m!r}
max_wake_rows = {a.max_wake_rows}

[aero.effects]
added_mass = false
wing_interaction = true
tip_vortex_downwash = true
"""


def scene_text(a):
    """The rig as a flapsim scene: the true model, no effect but the simple method's."""
    return f"""# The rig of tools/tethered_rig.py as a flapsim scene (written by that script).
name = "tethered_rig"
description = "trapezoid-winged butterfly on a balance, simple method C_n {a.c_n}"

[body.thorax]
mass_kg = 0.095e-3
length_m = 15e-3
width_m = 8e-3
com_offset_m = [0.0, 0.0, -4e-3]

[body.abdomen]
mass_kg = 0.105e-3
length_m = 20e-3
width_m = 5e-3
hinge_m = [-7.5e-3, 0.0, -4e-3]

[wing]
mass_kg = {a.wing_mass_kg if a.scene_wing_mass_kg is None else a.scene_wing_mass_kg!r}
root_m = [0.0, 4e-3, 0.0]
strips = {40 if a.aero == "simple" else a.strips}
chordwise = {1 if a.aero == "simple" else a.chordwise}

[wing.planform]
shape = "outline"
points_m = [[0.008, 0.0], [0.002, 0.049], [-0.014, 0.049], [-0.024, 0.0]]

[kinematics]
frequency_hz = {a.frequency_hz!r}

[kinematics.theta_t]
constant_deg = {a.thorax_deg!r}

[kinematics.beta]
fourier_deg = {{ mean = {a.beta_mean_deg!r}, cos = [{a.beta_amp_deg!r}], sin = [0.0] }}

[kinematics.eta]
fourier_deg = {{ mean = 0.0, cos = [0.0], sin = [{a.eta_amp_deg!r}] }}

[kinematics.theta]
fourier_deg = {{ mean = 0.0, cos = [0.0], sin = [{-a.theta_amp_deg!r}] }}

[flow]
speed_m_s = {a.speed_m_s!r}
direction = [-1.0, 0.0, 0.0]
density_kg_m3 = {RHO!r}
gravity_m_s2 = [0.0, 0.0, {-G!r}]

{aero_text(a)}
[run]
mode = "tethered"
duration_s = {a.wingbeats / a.frequency_hz!r}
dt_s = {1.0e-3 if a.aero == "simple" else 1.0 / (a.frequency_hz * a.steps_per_wingbeat)!r}
integrator = "rk4"
backend = "cpu-reference"
tare = true
"""


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--out", required=True)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--marker-noise-deg", type=float, default=0.5)
    p.add_argument("--force-noise", type=float, default=0.02, help="fraction of each channel's RMS")
    p.add_argument("--variation", type=float, default=0.03, help="wingbeat-to-wingbeat amplitude variation (sd, fraction)")
    p.add_argument("--wingbeats", type=float, default=8.0)
    p.add_argument("--c-n", type=float, default=2.2)
    p.add_argument("--frequency-hz", type=float, default=6.0)
    p.add_argument("--speed-m-s", type=float, default=1.0)
    p.add_argument("--thorax-deg", type=float, default=31.0)
    p.add_argument("--beta-mean-deg", type=float, default=20.0)
    p.add_argument("--beta-amp-deg", type=float, default=55.0)
    p.add_argument("--eta-amp-deg", type=float, default=10.0)
    p.add_argument("--theta-amp-deg", type=float, default=20.0)
    p.add_argument("--wing-mass-kg", type=float, default=0.019e-3)
    p.add_argument("--balance-hz", type=float, default=52.3)
    p.add_argument("--balance-damping", type=float, default=0.08)
    p.add_argument("--video-hz", type=float, default=125.0)
    p.add_argument("--added-mass", type=float, default=0.0, help="hidden added mass, amplitude (1: a flat plate's)")
    p.add_argument("--damming", type=float, default=0.0, help="hidden damming, amplitude of its momentum flux")
    p.add_argument("--skin-friction", type=float, default=0.0, help="hidden skin friction, C_f per side")
    p.add_argument("--rotational", type=float, default=0.0, help="hidden rotational force, amplitude (1: Sane & Dickinson's)")
    p.add_argument("--inflow", type=float, default=0.0, help="hidden induced inflow, gain (1: momentum theory's)")
    p.add_argument("--inflow-lag", type=float, default=1.0, help="the inflow's apparent mass, multiple of a disc's")
    p.add_argument("--added-mass-wing-frame", type=float, default=0.0, help="hidden added mass on d(v.n)/dt (Sane & Dickinson 2001's form), amplitude")
    p.add_argument("--damming-squeeze", type=float, default=0.0, help="hidden squeeze-film pressure between the closing wings, amplitude")
    p.add_argument("--inflow-window", type=float, default=0.0, help="hidden downwash following the force's mean over the last half wingbeat, gain")
    p.add_argument("--stall-speed-m-s", type=float, default=0.0, help="hidden normal force saturating at this normal speed (not in flapsim's library)")
    p.add_argument("--weight-removed", choices=["tared", "pose"], default="tared", help="how the balance's weight was removed: tared once at t = 0, or pose by pose")
    p.add_argument("--declare-weight-removed", action="store_true", help="write how the weight was removed into the sidecar ([rig] weight_removed)")
    p.add_argument("--delayed-normal-force", type=float, default=0.0, help="hidden delay of the normal force, wingbeats (not in flapsim's library)")
    p.add_argument("--time-offset-s", type=float, default=0.0, help="the force file's clock runs this far ahead of the kinematics'")
    p.add_argument("--moment-reference-m", type=float, nargs=2, default=[0.0, 0.0], metavar=("X", "Z"), help="the balance's moment is about this point (forward, up) from the tether point, m")
    p.add_argument("--declare-moment-reference", action="store_true", help="write the moment's reference point into the sidecar ([rig] moment_reference_m)")
    p.add_argument("--feathering-marker-offset-deg", type=float, default=0.0, help="the markers read the feathering angle this much high")
    p.add_argument("--scene-c-n", type=float, default=None, help="C_n written into scene.toml (default: the rig's)")
    p.add_argument("--scene-wing-mass-kg", type=float, default=None, help="wing mass written into scene.toml (default: the rig's)")
    p.add_argument("--aero", choices=["simple", "lattice"], default="simple",
                   help="the wings' aerodynamics: Senda's simple method or a vortex lattice (tools/rig_lattice.py)")
    p.add_argument("--strips", type=int, default=10, help="lattice: spanwise strips a wing")
    p.add_argument("--chordwise", type=int, default=1, help="lattice: chordwise elements")
    p.add_argument("--steps-per-wingbeat", type=int, default=40, help="lattice: time steps a wingbeat")
    p.add_argument("--core-radius-m", type=float, default=1e-3, help="lattice: the wake's Lamb-Oseen core radius")
    p.add_argument("--max-wake-rows", type=int, default=40, help="lattice: wake rows kept a wing")
    p.add_argument("--camber", type=float, default=0.0, help="lattice: hidden camber, height over chord")
    p.add_argument("--incidence-deg", type=float, default=0.0, help="lattice: hidden mount incidence")
    p.add_argument("--twist-amp-deg", type=float, default=0.0, help="lattice: hidden twist's amplitude at the tip")
    p.add_argument("--twist-phase", type=float, default=0.0, help="lattice: hidden twist's phase, wingbeats")
    p.add_argument("--twist-mean-deg", type=float, default=0.0, help="lattice: hidden steady twist at the tip")
    p.add_argument("--lev", type=float, default=0.0, help="lattice: hidden leading-edge vortex lift, Polhamus's share")
    a = p.parse_args()
    for name, value, low in [("--strips", a.strips, 1), ("--chordwise", a.chordwise, 1),
                             ("--steps-per-wingbeat", a.steps_per_wingbeat, 4), ("--max-wake-rows", a.max_wake_rows, 1)]:
        if value < low:
            p.error(f"{name} is {value}: at least {low} expected")
    if not (a.core_radius_m >= 0 and abs(a.camber) < 0.5 and a.lev >= 0):
        p.error("--core-radius-m and --lev must be 0 or more, --camber between -0.5 and 0.5 (height over chord)")
    lattice_only = [a.camber, a.incidence_deg, a.twist_amp_deg, a.twist_mean_deg, a.lev]
    if a.aero == "simple" and any(lattice_only):
        p.error("--camber, --incidence-deg, --twist-*, --lev act on the lattice: add --aero lattice")
    if a.aero == "lattice" and (a.inflow or a.delayed_normal_force or a.scene_c_n is not None):
        p.error("--inflow, --delayed-normal-force and --scene-c-n act on the simple method, not --aero lattice")
    rig = Rig(a)
    os.makedirs(a.out, exist_ok=True)
    duration = a.wingbeats / a.frequency_hz
    rig.prepare_inflow(duration)
    rig.prepare_lattice(duration)
    # kinematics: every frame's angles with marker noise
    tk = np.arange(int(np.floor(duration * a.video_hz)) + 1) / a.video_hz
    angles = np.degrees(np.stack(rig.angles(tk), -1))
    noisy = angles + a.marker_noise_deg * rig.rng.standard_normal(angles.shape)
    # a marker reference that reads the feathering angle this much high
    noisy[:, 2] += a.feathering_marker_offset_deg
    with open(os.path.join(a.out, "kinematics.csv"), "w") as f:
        f.write("t [s],beta [deg],eta [deg],theta [deg]\n")
        for ti, row in zip(tk, noisy):
            f.write(f"{ti:.6f},{row[0]:.6f},{row[1]:.6f},{row[2]:.6f}\n")
    # forces: the balance's reading of the true force, with noise
    tf, reading = rig.balance_reading(duration)
    rms = np.sqrt((reading ** 2).mean(0))
    noise = a.force_noise * rms[None, :] * rig.rng.standard_normal(reading.shape)
    measured = reading + noise
    with open(os.path.join(a.out, "forces.csv"), "w") as f:
        f.write("t [s],lift [mN],drag [mN],moment [mN m]\n")
        for ti, row in zip(tf + a.time_offset_s, measured):
            f.write(f"{ti:.6f},{1e3 * row[0]:.9e},{1e3 * row[1]:.9e},{1e3 * row[2]:.9e}\n")
    with open(os.path.join(a.out, "measurement.toml"), "w") as f:
        f.write(
            '[files]\nkinematics = "kinematics.csv"\nforces = "forces.csv"\n\n'
            f"[instrument]\nbalance_hz = {a.balance_hz!r}\nbalance_damping = {a.balance_damping!r}\n\n"
            f"[rig]\nflow_speed_m_s = {a.speed_m_s!r}\nthorax_angle_deg = {a.thorax_deg!r}\n"
            f"kinematics_hz = {a.video_hz!r}\nforces_hz = 1000.0\n"
        )
        if a.declare_weight_removed:
            f.write(f'weight_removed = "{ {"tared": "tared", "pose": "pose_by_pose"}[a.weight_removed] }"\n')
        if a.declare_moment_reference:
            f.write(f"moment_reference_m = [{a.moment_reference_m[0]!r}, {a.moment_reference_m[1]!r}]\n")
    with open(os.path.join(a.out, "scene.toml"), "w") as f:
        f.write(scene_text(a))
    if a.aero == "lattice":
        # the lattice's own loads at its steps, before the balance: the air's force on both
        # wings along the balance's axes and its pitching moment about the tether point
        with open(os.path.join(a.out, "lattice_loads.csv"), "w") as f:
            f.write("t [s],force_x [N],force_z [N],moment [N m]\n")
            for ti, fx, fz, m in zip(rig.lattice_t, *rig.lattice_f):
                f.write(f"{ti:.9f},{fx:.9e},{fz:.9e},{m:.9e}\n")
    truth = {k: v for k, v in vars(a).items() if k != "out"}
    truth["channel_rms"] = {"lift": rms[0], "drag": rms[1], "moment": rms[2]}
    truth["force_noise_sd"] = {"lift": a.force_noise * rms[0], "drag": a.force_noise * rms[1], "moment": a.force_noise * rms[2]}
    with open(os.path.join(a.out, "truth.json"), "w") as f:
        json.dump(truth, f, indent=1)


if __name__ == "__main__":
    main()
