"""A tour of flapsim from Python: run the butterfly, plot its lift and drag, diagnose a
synthetic measurement, and sweep the body angle over 20 runs.

    python examples/python_tour.py [OUT]      # writes into OUT (default out/python-tour)

Run from the repository root (the shipped scenes are read from scenes/).
"""

import sys
from pathlib import Path

import numpy as np

import flapsim


def main(out="out/python-tour"):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)

    # 1. a run of the shipped butterfly (seed 000's tethered Parantica sita), two wingbeats
    scene = flapsim.Scene.load("scenes/butterfly_senda.toml").with_edits({"run.cycles": 2.0})
    run = flapsim.run(scene)
    ts = run.timeseries
    print(f"{scene.name}: {len(run)} rows; mean lift {1e3 * ts['lift'].mean():.3f} mN")

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        wingbeats = ts["t"] * scene.frequency_hz
        fig, ax = plt.subplots(figsize=(7, 3.5))
        ax.plot(wingbeats, 1e3 * ts["lift"], label="lift")
        ax.plot(wingbeats, 1e3 * ts["drag"], label="drag")
        ax.set_xlabel("time [wingbeats]")
        ax.set_ylabel("force [mN]")
        ax.legend()
        fig.tight_layout()
        fig.savefig(out / "forces.png", dpi=120)
        print(f"wrote {out / 'forces.png'}")
    except ImportError:
        print("matplotlib is not installed: no plot")

    # 2. the model-measurement loop: a measurement made with damming on (the hidden truth),
    #    the model without it
    truth = scene.with_edits({"run.cycles": 4.0, "aero.effects.damming": {"coefficient": 2.0}})
    measurement = flapsim.synth(truth, out / "measurement", wingbeats=3)
    model = scene.with_edits({"run.cycles": 4.0, "aero.effects.damming": False})
    diagnosis = flapsim.diagnose(model, measurement, report=out / "diagnosis")
    best = diagnosis.best()
    print("diagnosis:", best["effect"] if best else "nothing significant", "-", diagnosis.finding)

    # 3. a sweep of the body angle, 20 runs on every core
    angles = np.linspace(10.0, 40.0, 20)
    swept = flapsim.sweep(
        scene.with_edits({"run.cycles": 1.0}),
        [{"kinematics.theta_t.constant_deg": float(a)} for a in angles],
        figures=["lift_mean", "drag_mean"],
    )
    table = swept.table()
    k = int(np.nanargmax(table["lift_mean"]))
    print(f"sweep: {len(swept)} runs; the most lift at {angles[k]:.1f} deg")
    return diagnosis, table


if __name__ == "__main__":
    main(*sys.argv[1:])
