#!/usr/bin/env python3
"""Sweeps the weights k1, k2, k3 of Q over the simplex on a scene and shows the result.

Every grid point is planned and verified (roboplace.sweep, as `roboplace sweep` does it); the
rows are printed as a table and, when matplotlib is installed, the simplex is drawn coloured by
a column of the rows (default: Q) and saved as a PNG. Without matplotlib the plot is skipped with
a note. From the repository's root, with the module on the path (docs/python.md):

    PYTHONPATH=build/python/module /usr/bin/python3 python/examples/sweep_weights.py
    PYTHONPATH=build/python/module /usr/bin/python3 python/examples/sweep_weights.py \
        --k-step 0.25 --metric c_r2 --plot sweep.png
"""

import argparse
import math
import pathlib
import sys

import roboplace

ROOT = pathlib.Path(__file__).resolve().parents[2]
DEFAULT_SCENE = ROOT / "data" / "scenes" / "phantom_dual_kr6.yaml"


def parse_arguments():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default=str(DEFAULT_SCENE), help="scene YAML file")
    parser.add_argument("--k-step", default="0.5",
                        help="grid step of k1, k2, k3; must divide 1 (0.5: 6 points)")
    parser.add_argument("--jobs", type=int, default=2, help="points planned at once")
    parser.add_argument("--metric", default="Q", help="column that colours the plot")
    parser.add_argument("--plot", default="sweep_weights.png",
                        help="PNG file to write; '' for no plot")
    return parser.parse_args()


def millimetres(metres):
    return "-" if math.isnan(metres) else f"{1000.0 * metres:.1f}"


def print_table(scene, rows):
    robots = len(scene.robot_names)
    header = f"{'id':>3} {'k1':>5} {'k2':>5} {'k3':>5} {'Q':>9}"
    header += "".join(f" {'c_r' + str(r + 1):>7}" for r in range(robots))
    header += "".join(f" {'phi_r' + str(r + 1):>7}" for r in range(robots))
    header += f" {'e 1/m':>7} {'J5 mm':>7} {'clear mm':>8} {'exec':>5}  result"
    print(header)
    for row in rows:
        line = f"{row['id']:>3} {row['k1']:>5g} {row['k2']:>5g} {row['k3']:>5g} {row['Q']:>9.4f}"
        line += "".join(f" {row[f'c_r{r + 1}']:>7.3f}" for r in range(robots))
        line += "".join(f" {row[f'phi_r{r + 1}']:>7.3f}" for r in range(robots))
        line += (f" {row['e']:>7.3f} {millimetres(row['min_j5_distance']):>7}"
                 f" {millimetres(row['min_clearance']):>8} {100 * row['execution_rate']:>4.0f}%")
        if not row["feasible"]:
            result = "infeasible: " + row["reason"]
        else:
            result = "ok" if row["execution_rate"] >= 1.0 else row["reason"]
        print(f"{line}  {result}")


def plot_simplex(scene, rows, metric, path):
    """The weight triangle, k1 at the left corner, k2 at the right, k3 at the top."""
    try:
        import matplotlib
    except ImportError:
        print("no plot: matplotlib is not installed (Debian: apt-get install python3-matplotlib)")
        return
    matplotlib.use("Agg")  # files only: no display needed
    import matplotlib.pyplot as plt

    def corner_xy(row):
        return row["k2"] + 0.5 * row["k3"], math.sqrt(3.0) / 2.0 * row["k3"]

    figure, axes = plt.subplots(figsize=(6.0, 5.4))
    axes.plot([0.0, 1.0, 0.5, 0.0], [0.0, 0.0, math.sqrt(3.0) / 2.0, 0.0], color="0.4", lw=1)
    executed = [row for row in rows if row["feasible"] and row["execution_rate"] >= 1.0]
    failed = [row for row in rows if row not in executed]
    if executed:
        xy = [corner_xy(row) for row in executed]
        points = axes.scatter([x for x, _ in xy], [y for _, y in xy], s=160,
                              c=[row[metric] for row in executed], cmap="viridis",
                              edgecolors="black", zorder=3)
        figure.colorbar(points, ax=axes, label=metric)
    if failed:
        xy = [corner_xy(row) for row in failed]
        axes.scatter([x for x, _ in xy], [y for _, y in xy], s=160, marker="x", color="red",
                     zorder=3, label="infeasible or not executed")
        axes.legend(loc="upper right")
    corners = {"k1": (0.0, 0.0, -22), "k2": (1.0, 0.0, -22), "k3": (0.5, math.sqrt(3.0) / 2, 14)}
    for name, (x, y, dy) in corners.items():
        axes.annotate(f"{name} = 1", (x, y), textcoords="offset points", xytext=(0, dy),
                      ha="center")
    axes.set_title(f"{scene.name}: {metric} over k1 + k2 + k3 = 1", pad=24)
    axes.set_xlim(-0.1, 1.1)
    axes.set_ylim(-0.12, 0.95)
    axes.set_aspect("equal")
    axes.axis("off")
    figure.savefig(path, dpi=120, bbox_inches="tight")
    print(f"plot written to {path}")


def main():
    args = parse_arguments()
    scene = roboplace.load_scene(args.scene)
    if args.metric not in roboplace.sweep_columns(scene):
        sys.exit(f"--metric: no column '{args.metric}' (columns: "
                 f"{', '.join(roboplace.sweep_columns(scene))})")
    rows = roboplace.sweep(scene, k_step=args.k_step, jobs=args.jobs)
    print(f"sweep {scene.name}: {len(rows)} points")
    print_table(scene, rows)
    if args.plot:
        plot_simplex(scene, rows, args.metric, args.plot)
    return 0


if __name__ == "__main__":
    sys.exit(main())
