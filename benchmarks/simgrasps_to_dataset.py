"""Convert a simgrasps set (independent MuJoCo labels) to the wrenchspace dataset format.

Run:  python benchmarks/simgrasps_to_dataset.py SIMGRASPS_DIR OUT_DIR [--label nominal|rate]

A simgrasps directory (``README.md`` there) holds ``grasps.csv`` (one row per grasp: centre,
unit closing axis from the left pad to the right pad, approach from the palm to the
fingertips, along which gravity acts during the lift, the nominal outcome ``success``, the
``success_rate`` of the perturbed repeats, ``mu``, ``mass`` and ``closing_force``),
``grasps/<object>.json`` (the open width before closing, the settled object pose in the
hand and the contacts, per grasp) and ``meshes/<object>.obj`` (metres, centre of mass at
the origin). The conversion:

- ``grasps.csv``: ``center``, ``axis`` (jaw 0 is the left pad: it closes along ``+axis``,
  as in :class:`wrenchspace.ParallelJawGrasp`), ``approach``, ``gravity`` = the approach
  direction, ``force`` = the closing force, ``mu``, ``mass``, ``com`` = 0, ``opening`` = the
  jaws' opening before closing (the sampler's line width plus the open clearance on both
  sides), and ``label`` = the nominal outcome (``--label nominal``, default) or the success
  rate of the perturbed repeats (``--label rate``);
- ``gripper.json``: the simulated gripper's description in the README and
  ``sim_params.json``: 20 x 20 mm pads, 5 mm thick, whose stiffness per area follows from
  the stated indentation (about 0.4 mm at 8 N on a flat face: ``k = F / (A d) = 5e7 Pa/m``);
  the pads can be pressed in up to their spheres' radius (2.5 mm); the finger boxes (6 mm
  thick behind each pad, from its upper edge 80 mm back) and the palm (30 mm across, 10 mm
  deep, its face 70 mm behind the pad centres, where the fingers end); the largest
  opening;
- ``meshes/``: the meshes, copied;
- ``settled.csv``: per grasp the simulator's settled object pose in the hand (translation,
  quaternion ``w, x, y, z``) and the angle it turned while closing, for
  ``benchmarks/bench_simgrasps.py``.
"""

from __future__ import annotations

import argparse
import csv
import json
import shutil
from pathlib import Path

import numpy as np

#: The stated indentation of a pad at the closing force on a flat face (simgrasps README).
FLAT_INDENTATION = 0.0004


def gripper_description(params: dict) -> dict:
    """The simulated gripper as a wrenchspace gripper file (SI units)."""
    pad = params["pad_half"]  # half sizes: thickness (x), width (y), height (z)
    finger = params["finger_half"]
    area = 4.0 * pad[1] * pad[2]
    force = float(params["closing_force"])
    return {
        "name": "simgrasps-pads",
        "pad_width": 2.0 * pad[1],
        "pad_height": 2.0 * pad[2],
        "pad_thickness": 2.0 * pad[0],
        "stiffness": force / (area * FLAT_INDENTATION),
        # The pad is a bed of spheres of radius pad_half[0]: pressed deeper than that,
        # the finger behind it would meet the object.
        "max_depth": float(pad[0]),
        "max_opening": float(params["max_opening"]),
        "max_force": force,
        "finger_thickness": 2.0 * finger[0],
        # The finger box (2 * finger_half[2] tall) stands behind its pad from the pad's
        # upper edge back towards the palm (the simulator's finger contacts lie between
        # 52 mm behind the pad centre and its upper edge).
        "finger_length": 2.0 * finger[2] - 2.0 * pad[2],
        "finger_tip": 0.0,
        # The palm: its face palm_z + palm_half[2] behind the pad centres.
        "palm_distance": float(-params["palm_z"] - params["palm_half"][2]),
        "palm_depth": 2.0 * params["palm_half"][2],
        "palm_width": 2.0 * params["palm_half"][1],
    }


def rotation_angle_deg(q_settled: np.ndarray, q_nominal: np.ndarray) -> float:
    """Angle between two unit quaternions (w, x, y, z), degrees."""
    c = abs(float(np.dot(q_settled, q_nominal)))
    return float(np.degrees(2.0 * np.arccos(min(1.0, c))))


def nominal_quaternion(axis: np.ndarray, approach: np.ndarray) -> np.ndarray:
    """The object's orientation in the hand before closing, as (w, x, y, z)."""
    from scipy.spatial.transform import Rotation

    R_hand = np.column_stack([axis, np.cross(approach, axis), approach])  # hand in object
    x, y, z, w = Rotation.from_matrix(R_hand.T).as_quat()
    return np.array([w, x, y, z])


def convert(src: Path, out: Path, label: str = "nominal") -> Path:
    """Write the dataset for the simgrasps directory ``src`` to ``out``; returns ``out``."""
    params = json.loads((src / "sim_params.json").read_text())
    rows = list(csv.DictReader((src / "grasps.csv").open(newline="")))
    per_object = {}
    for name in sorted({r["object"] for r in rows}):
        data = json.loads((src / "grasps" / f"{name}.json").read_text())
        per_object[name] = {g["grasp_id"]: g for g in data["grasps"]}
    out.mkdir(parents=True, exist_ok=True)
    (out / "meshes").mkdir(exist_ok=True)
    for name in per_object:
        shutil.copyfile(src / "meshes" / f"{name}.obj", out / "meshes" / f"{name}.obj")
    (out / "gripper.json").write_text(json.dumps(gripper_description(params), indent=2))
    columns = ["object", *(f"center_{c}" for c in "xyz"), *(f"axis_{c}" for c in "xyz")]
    columns += ["label", *(f"approach_{c}" for c in "xyz"), *(f"gravity_{c}" for c in "xyz")]
    columns += ["force", "mu", "mass", "com_x", "com_y", "com_z", "opening"]
    settled_cols = ["row", "object", "grasp_id", "tx", "ty", "tz", "qw", "qx", "qy", "qz"]
    settled_cols += ["turned_deg", "jaw_width", "success", "fail_mode"]
    with (
        (out / "grasps.csv").open("w", newline="") as f,
        (out / "settled.csv").open("w", newline="") as fs,
    ):
        w, ws_ = csv.writer(f), csv.writer(fs)
        w.writerow(columns)
        ws_.writerow(settled_cols)
        for i, r in enumerate(rows, 1):
            g = per_object[r["object"]][int(r["grasp_id"])]
            centre = [float(r[f"c{c}"]) for c in "xyz"]
            axis = np.array([float(r[f"a{c}"]) for c in "xyz"])
            approach = np.array([float(r[f"v{c}"]) for c in "xyz"])
            value = r["success"] if label == "nominal" else r["success_rate"]
            w.writerow(
                [
                    r["object"],
                    *centre,
                    *axis,
                    value,
                    *approach,
                    *approach,
                    r["closing_force"],
                    r["mu"],
                    r["mass"],
                    0.0,
                    0.0,
                    0.0,
                    g["jaw_open_width_before_closing_m"],
                ]
            )
            pose = g.get("object_pose_in_hand_settled") or {}
            if pose:
                q = np.asarray(pose["quat"], dtype=float)
                turned = rotation_angle_deg(q, nominal_quaternion(axis, approach))
                vals = [*pose["t"], *q, turned]
            else:
                vals = [""] * 8
            row = [i, r["object"], r["grasp_id"], *vals, r["jaw_width_at_contact"]]
            ws_.writerow([*row, r["success"], r["fail_mode"]])
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("src", type=Path, help="a simgrasps directory")
    parser.add_argument("out", type=Path, help="the dataset directory to write")
    parser.add_argument(
        "--label",
        choices=("nominal", "rate"),
        default="nominal",
        help="the nominal outcome (default) or the perturbed repeats' success rate",
    )
    args = parser.parse_args()
    convert(args.src, args.out, args.label)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
