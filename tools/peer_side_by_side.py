#!/usr/bin/env python3
"""Runs the peer (PteraSoftware) and flapsim on the same "flap" cases side by side, in one run on
one machine, and prints both wall times and their ratio (issue 4; ../shared/docs/BENCH-CASES.md).

The peer is not part of flapsim: install it into a virtual environment first, e.g.
    python3 -m venv /tmp/ptera && /tmp/ptera/bin/pip install pterasoftware==5.1.0
then run this script with that interpreter from the repository root:
    NUMBA_NUM_THREADS=3 /tmp/ptera/bin/python tools/peer_side_by_side.py u1 u5 [--theta 0.5 --theta 0.9] [--repeat 3] [--cycles 6]
(NUMBA_NUM_THREADS=3 gives the peer both cores here: it caps itself at three quarters of the
pool.) flapsim is run as `target/release/flapsim` (build it with `cargo build --release`), twice:
with direct sums, as the shipped scene says (the peer's method), and with the free wake through the
treecode (`[aero.vortex] far_field_theta = 0.5`, a copy of the scene with that line added); each
run's last-cycle mean C_L and C_D are printed next to its wall time, and for the treecode runs
their difference from flapsim's direct sums.

The peer compiles its kernels with numba on their first call, which would fall inside the first
case's timing (U1 22.6 s against 9.6-10.6 s warm, 2026-12-17): before anything is timed the
script runs one small warm-up case of the peer (4 x 2 panels, one cycle of 10 steps, free wake),
says so and prints how long it took; every peer time after it is warm.
"""
import math, os, subprocess, sys, tempfile, time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from peer_cases import coefficients  # noqa: E402

CASES = {  # name: (spanwise, chordwise, cycles, free wake, flap amplitude deg, steps a cycle)
    # steps a cycle: 10 nc (dt = c / (nc U)), except U6, whose 120 steps (BENCH-CASES.md's
    # table, and its 1904 wake rings) are 40 a cycle: the peer's figures there, C_L 0.340 and
    # C_D -0.136, are its results at dt = c / (4U) (at dt = c / U it gives 0.3465 and -0.0929)
    "u1": (16, 4, 3, True, 15.0, 40),
    "u2": (16, 4, 3, False, 15.0, 40),
    "u5": (32, 8, 3, True, 15.0, 80),
    "u6": (16, 1, 3, True, 15.0, 40),
    "u8": (16, 4, 3, True, 0.0, 40),
}


def peer(ns, nc, cycles, free, amp, per_cycle):
    """The case in the peer's API (5.1.0): returns (solver wall s, mean C_L and C_D over the
    last cycle's steps)."""
    import pterasoftware as ps

    # a symmetric section: the lattice lies on its camber line, so the wing is a flat plate
    plate = ps.geometry.airfoil.Airfoil(name="naca0012")
    root = ps.geometry.wing_cross_section.WingCrossSection(
        airfoil=plate, num_spanwise_panels=ns, chord=1.0, Lp_Wcsp_Lpp=(0.0, 0.0, 0.0), spanwise_spacing="uniform")
    tip = ps.geometry.wing_cross_section.WingCrossSection(
        airfoil=plate, num_spanwise_panels=None, chord=1.0, Lp_Wcsp_Lpp=(0.0, 4.0, 0.0))
    wing = ps.geometry.wing.Wing(wing_cross_sections=[root, tip], num_chordwise_panels=nc, chordwise_spacing="uniform")
    airplane = ps.geometry.airplane.Airplane(wings=[wing])
    mv = ps.movements
    wing_movement = mv.wing_movement.WingMovement(
        base_wing=wing,
        wing_cross_section_movements=[
            mv.wing_cross_section_movement.WingCrossSectionMovement(base_wing_cross_section=root),
            mv.wing_cross_section_movement.WingCrossSectionMovement(base_wing_cross_section=tip),
        ],
        ampAngles_Gs_to_Wn_ixyz=(amp, 0.0, 0.0),
        periodAngles_Gs_to_Wn_ixyz=(1.0 if amp > 0 else 0.0, 0.0, 0.0),
    )
    airplane_movement = mv.airplane_movement.AirplaneMovement(base_airplane=airplane, wing_movements=[wing_movement])
    operating_point = ps.operating_point.OperatingPoint(rho=1.225, vCg__E=10.0, alpha=5.0)
    movement = mv.movement.Movement(
        airplane_movements=[airplane_movement],
        operating_point_movement=mv.operating_point_movement.OperatingPointMovement(base_operating_point=operating_point),
        delta_time=1.0 / per_cycle,
        num_steps=cycles * per_cycle,
    )
    problem = ps.problems.UnsteadyProblem(movement=movement)
    solver = ps.unsteady_ring_vortex_lattice_method.UnsteadyRingVortexLatticeMethodSolver(problem)
    start = time.perf_counter()
    solver.run(prescribed_wake=not free, calculate_streamlines=False, show_progress=False)
    wall = time.perf_counter() - start
    # the means of the last cycle's per-step coefficients (wind axes: x drag backwards, z lift
    # up): the peer's own final-cycle mean skips a step (BENCH-CASES.md), which moved U1's C_L
    # from 0.345 to 0.374 in an earlier version of this script
    last = [sp.airplanes[0].forceCoefficients_W for sp in problem.steady_problems[-per_cycle:]]
    return wall, sum(-c[2] for c in last) / len(last), sum(-c[0] for c in last) / len(last)


# The warm-up case: (spanwise, chordwise, cycles, free wake, flap amplitude deg, steps a cycle).
WARM_UP = (4, 2, 1, True, 15.0, 10)


def warm_up():
    """Runs the peer's warm-up case (its numba kernels compiled) and returns its wall time, s."""
    start = time.perf_counter()
    peer(*WARM_UP)
    return time.perf_counter() - start


def flapsim(case, theta=None, cycles=None):
    """flapsim's process wall time (s) and last-cycle mean C_L, C_D on the case's scene, with
    direct sums (`theta` None) or the treecode at that opening angle, over `cycles` cycles (None:
    the scene's)."""
    scene = f"scenes/peer_flap_{case}.toml"
    text = open(scene).read()
    with tempfile.TemporaryDirectory() as out:
        if cycles is not None:
            assert "\ncycles = " in text
            head, tail = text.split("\ncycles = ", 1)
            text = head + f"\ncycles = {cycles}" + tail[tail.index("\n"):]
        if theta is not None or cycles is not None:
            assert "[aero.vortex]\n" in text
            if theta is not None:
                text = text.replace("[aero.vortex]\n", f"[aero.vortex]\nfar_field_theta = {theta}\n", 1)
            scene = os.path.join(out, f"peer_flap_{case}_tree.toml")
            open(scene, "w").write(text)
        start = time.perf_counter()
        subprocess.run(["target/release/flapsim", "run", scene, "--out", out, "--quiet", "--backend", "cpu"],
                       check=True, stderr=subprocess.DEVNULL)
        wall = time.perf_counter() - start
        direction = [float(v) for v in text.split("direction = [")[1].split("]")[0].split(",")]
        cl, cd = coefficients(os.path.join(out, "timeseries.csv"), (direction[0], direction[2]), 4.0,
                              0.5 * 1.225 * 100.0)
        return wall, cl, cd


def main():
    """Arguments: the cases (default u1 u5), and `--theta T` (repeatable) for the treecode's opening
    angles (default 0.5); `--repeat N` runs each flapsim variant N times and reports the fastest
    (the peer once: its solve takes seconds). dC_L and dC_D: the treecode run's last-cycle means
    against flapsim's direct sums, per cent. `--cycles N` runs every case for N cycles instead of
    its own (the wake, kept whole, grows with them: how both codes' costs grow)."""
    args, thetas, repeat, cycles = sys.argv[1:], [], 1, None
    while "--theta" in args:
        i = args.index("--theta")
        thetas.append(float(args[i + 1]))
        del args[i:i + 2]
    if "--repeat" in args:
        i = args.index("--repeat")
        repeat = int(args[i + 1])
        del args[i:i + 2]
    if "--cycles" in args:
        i = args.index("--cycles")
        cycles = int(args[i + 1])
        del args[i:i + 2]
    cases = args or ["u1", "u5"]
    variants = [("direct", None)] + [(f"treecode theta {t}", t) for t in (thetas or [0.5])]
    ns, nc, warm_cycles, _, _, per_cycle = WARM_UP
    print(f"peer warm-up ({ns} x {nc} panels, {warm_cycles} cycle of {per_cycle} steps, free wake; "
          f"numba compiles its kernels here): {warm_up():.1f} s; the peer's times below are warm", flush=True)
    print(f"{'case':5} {'peer solve s':>13} {'peer C_L':>9} {'peer C_D':>9} | {'flapsim':>22} {'s':>7} {'C_L':>8} {'C_D':>8} {'ratio':>7} {'dC_L %':>7} {'dC_D %':>7}")
    for case in cases:
        ns, nc, own, free, amp, per_cycle = CASES[case]
        wall, cl, cd = peer(ns, nc, cycles or own, free, amp, per_cycle)
        direct = None
        for label, theta in variants:
            runs = [flapsim(case, theta, cycles) for _ in range(repeat)]
            ours, ocl, ocd = min(runs)
            if theta is None:
                direct = (ocl, ocd)
                versus = f"{'':>7} {'':>7}"
            else:
                versus = f"{100 * (ocl / direct[0] - 1):7.3f} {100 * (ocd / direct[1] - 1):7.3f}"
            print(f"{case:5} {wall:13.2f} {cl:9.4f} {cd:9.4f} | {label:>22} {ours:7.2f} {ocl:8.4f} {ocd:8.4f} {wall / ours:7.1f} {versus}", flush=True)


if __name__ == "__main__":
    main()
