"""Make the user guide's figures (docs/figures/*.png) with the command line and the API.

Run:  python docs/make_figures.py   (about two minutes on one core; the figures are
committed, so the docs build does not run this)
"""

from __future__ import annotations

import csv
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
FIG = HERE / "figures"


def ws(*args: str) -> None:
    """One wrenchspace command, which must succeed."""
    subprocess.run(
        [sys.executable, "-m", "wrenchspace", *args], check=True, stdout=subprocess.DEVNULL
    )


def suction_figure(path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from wrenchspace import BELLOWS_20MM, SuctionGrasp, suction_metrics
    from wrenchspace.bundled import bundled
    from wrenchspace.plotting import plot_suction

    obj = bundled("vase")
    fig = plt.figure(figsize=(9, 4.5))
    for k, (point, approach) in enumerate(
        (([0, 0, 0.095], [0, 0, -1]), ([0.03, 0, 0.05], [-1, 0, 0]))
    ):
        m = suction_metrics(obj, SuctionGrasp(point, approach), BELLOWS_20MM, n=20)
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        plot_suction(obj.mesh, m["seal"]["point"], approach, BELLOWS_20MM, ax)
        seal = "seal" if m["seal"]["formed"] else f"no seal ({m['seal']['reason']})"
        ax.set_title(f"{seal}\nWR {m['wr']:.0f}, RWR {m['rwr']:.2f}", fontsize=9)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_zlabel("z (m)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def prehension_trial(folder: Path) -> tuple[Path, Path]:
    """A two-digit pinch of a handle, squeezed harder halfway (synthetic)."""
    layout = {
        "mass": 0.5,
        "digits": [
            {
                "name": "thumb",
                "rotation": [[0, 0, -1], [0, 1, 0], [1, 0, 0]],
                "position": [-0.03, 0, 0],
            },
            {
                "name": "index",
                "rotation": [[0, 0, 1], [0, 1, 0], [-1, 0, 0]],
                "position": [0.03, 0, 0],
            },
        ],
    }
    (folder / "handle.json").write_text(json.dumps(layout))
    rng = np.random.default_rng(0)
    t = np.linspace(0.0, 5.0, 500)
    squeeze = 4.0 + 3.0 / (1.0 + np.exp(-(t - 2.5) * 4.0))
    with (folder / "trial.csv").open("w", newline="") as f:
        w = csv.writer(f)
        head = ["time"] + [
            f"{d}_{c}" for d in ("thumb", "index") for c in ("fx", "fy", "fz", "mx", "my", "mz")
        ]
        pose = ["handle_x", "handle_y", "handle_z", "handle_qw", "handle_qx", "handle_qy"]
        w.writerow([*head, *pose, "handle_qz"])
        for k, tk in enumerate(t):
            row = [tk]
            for _ in range(2):
                f = [rng.normal(0, 0.05), 0.5 * 9.81 * 0.5 + rng.normal(0, 0.05), -squeeze[k]]
                row += [*f, rng.normal(0, 1e-4), rng.normal(0, 1e-4), rng.normal(0, 1e-4)]
            w.writerow([*row, 0, 0, 0, 1, 0, 0, 0])
    return folder / "trial.csv", folder / "handle.json"


def main() -> None:
    FIG.mkdir(exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        ws("objects", "--export", str(tmp))
        # a 5 deg tilt on the bracket's two parallel faces: the object turns into the pads
        ws("grasp", str(tmp / "bracket.stl"), "--center", "0.0326", "0.0103", "0.003", "--axis",
           "0", "-0.0872", "0.9962", "--approach", "-1", "0", "0", "--model", "6dfc",
           "--plot", str(FIG / "grasp.png"))  # fmt: skip
        ws("plan", "--object", "bracket", "--model", "6dfc", "--candidates", "60", "--robust",
           "5", "--poses", "1", "--top", "3", "--plot", str(FIG / "plan.png"))  # fmt: skip
        suction_figure(FIG / "suction.png")
        ws("tactile", "--example", "--plot", str(FIG / "tactile.png"))
        trial, layout = prehension_trial(tmp)
        ws(
            "prehension",
            str(trial),
            "--layout",
            str(layout),
            "--plot",
            str(FIG / "prehension.png"),
        )
        ws("icr", "--object", "bracket", "--random", "3", "--plot", str(FIG / "icr.png"))
        ws(
            "simulate",
            "--object",
            "vase",
            "--grasps",
            "30",
            "--trials",
            "3",
            "--out",
            str(tmp / "ds"),
        )
        ws("evaluate", str(tmp / "ds"), "--models", "point,6dfc", "--robust", "3", "--plot",
           str(FIG / "evaluation.png"))  # fmt: skip
    for p in sorted(FIG.glob("*.png")):
        print(p.relative_to(HERE.parent), f"{p.stat().st_size / 1e3:.0f} kB")


if __name__ == "__main__":
    main()
