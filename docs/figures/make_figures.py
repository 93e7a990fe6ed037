#!/usr/bin/env python3
"""Makes the evaluation's figures (issue 7) as SVG, after the paper's Figs. 2, 4, 5, 6 and 7.

    FLUENTGRASP_TASKMAP_DIR=/tmp/maps python3 docs/figures/make_figures.py --build build \
        --results docs/figures/evaluation_results.json

Inputs: the CLI's JSON (`fluentgrasp plan --local --json --history` per placement, `fluentgrasp
taskmap show --json --list-samples`) and the results file of `bench/evaluation_bench`.
Needs python3-matplotlib (Debian: apt-get install python3-matplotlib).
"""

import argparse
import json
import math
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PLACEMENTS = ["near", "far", "left"]
GRASP_POINT_H = (0.0, 0.0, 0.035)  # the grasp centre ahead of the palm (task_map_builder.h)


def run_json(cmd):
    print("  $", " ".join(cmd), file=sys.stderr)
    out = subprocess.run(cmd, check=False, capture_output=True, text=True)
    if not out.stdout.strip():
        sys.exit(f"no output from {' '.join(cmd)}: {out.stderr}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def rotate(q_xyzw, v):
    """R(q) v for a unit quaternion (x, y, z, w)."""
    x, y, z, w = q_xyzw
    # v + 2 w (u × v) + 2 u × (u × v), u = (x, y, z)
    ux = (y * v[2] - z * v[1], z * v[0] - x * v[2], x * v[1] - y * v[0])
    uux = (y * ux[2] - z * ux[1], z * ux[0] - x * ux[2], x * ux[1] - y * ux[0])
    return tuple(v[i] + 2.0 * w * ux[i] + 2.0 * uux[i] for i in range(3))


def fig6_costs(plans, out):
    """Cost terms over the iterations, one panel per placement (paper Fig. 6)."""
    fig, axes = plt.subplots(1, len(plans), figsize=(4.2 * len(plans), 3.6), sharey=True)
    for ax, (placement, plan) in zip(axes, plans.items()):
        history = plan.get("history", [])
        if not history:
            ax.set_title(f"{placement}: no history ({plan['status']})")
            continue
        it = [h["iteration"] for h in history]
        names = list(history[0]["costs"].keys())
        for name in names + ["total"]:
            values = [h["total"] if name == "total" else h["costs"][name] for h in history]
            if max(abs(v) for v in values) == 0.0:
                continue
            style = dict(color="black", linewidth=2) if name == "total" else {}
            # the quality term is negative for force closure: plot its magnitude
            label = f"|{name}|" if min(values) < 0 else name
            ax.semilogy(it, [max(abs(v), 1e-9) for v in values], label=label, **style)
        ax.set_title(f"{placement}: {plan['status']}, {plan['iterations']} it., "
                     f"{plan['grasp']['total_ms']:.0f} ms" if "grasp" in plan else placement)
        ax.set_xlabel("iteration")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("cost (weighted)")
    axes[-1].legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)


def fig2_clusters(taskmap, out):
    """The task map's grasp centres in the basket frame, coloured by cluster (paper Fig. 2)."""
    samples = taskmap["samples"]
    points = []
    for s in samples:
        d = rotate(s["q_OH_xyzw"], GRASP_POINT_H)
        points.append(tuple(s["p_OH_m"][i] + d[i] for i in range(3)))
    fig = plt.figure(figsize=(11, 4.2))
    cmap = plt.get_cmap("tab10")
    views = [("x [m]", "y [m]", 0, 1, "from above"), ("x [m]", "z [m]", 0, 2, "from the side"),
             ("y [m]", "z [m]", 1, 2, "from the front")]
    for k, (xl, yl, a, b, title) in enumerate(views):
        ax = fig.add_subplot(1, 3, k + 1)
        for c in sorted({s["cluster"] for s in samples}):
            idx = [i for i, s in enumerate(samples) if s["cluster"] == c]
            closure = [i for i in idx if samples[i]["quality"] < 0]
            other = [i for i in idx if samples[i]["quality"] >= 0]
            color = "lightgray" if c < 0 else cmap(c % 10)
            label = "outlier" if c < 0 else f"cluster {c} ({len(idx)})"
            ax.scatter([points[i][a] for i in closure], [points[i][b] for i in closure], s=6, color=color,
                       label=label)
            ax.scatter([points[i][a] for i in other], [points[i][b] for i in other], s=6, facecolors="none",
                       edgecolors=color, linewidths=0.5)
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_title(title)
        ax.grid(True, alpha=0.3)
    fig.axes[0].legend(fontsize=7, markerscale=2)
    fig.suptitle(f"task map {taskmap['signature']}: {taskmap['num_samples']} grasps, "
                 f"{taskmap['num_force_closure']} force closure (filled), {len(taskmap['clusters'])} clusters")
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)


def fig4_rotation(results, out):
    """Raw and smoothed quality over a rotation of the hand about its approach axis (Fig. 4)."""
    fig, axes = plt.subplots(1, len(PLACEMENTS), figsize=(4.2 * len(PLACEMENTS), 3.4), sharey=True)
    for ax, placement in zip(axes, PLACEMENTS):
        rot = results["figures"][placement].get("rotation")
        if rot is None:
            ax.set_title(f"{placement}: no grasp")
            continue
        deg = [math.degrees(a) for a in rot["angle_rad"]]
        ax.step(deg, rot["raw_quality"], where="mid", color="gray", label="raw (nearest map grasp)")
        ax.plot(deg, rot["smoothed_quality"], color="tab:blue", linewidth=2, label="smoothed (20)")
        if "regrasp_quality" in rot:  # the hand closed at each rotated pose (the grasp check)
            pts = [(math.degrees(a), q) for a, q in zip(rot["regrasp_angle_rad"], rot["regrasp_quality"]) if q is not None]
            if pts:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], "o", color="tab:red", markersize=2.5,
                        label="re-grasped (hand closed there)")
        ax.axhline(0.0, color="black", linewidth=0.5)
        ax.set_title(f"{placement}: about grasp {rot['sample']}'s approach axis")
        ax.set_xlabel("hand rotation [deg]")
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel("quality (< 0: force closure)")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)


def fig5_along(results, out):
    """Proximity (18) and quality (20) costs of the hand pose along each trajectory (Fig. 5)."""
    fig, axes = plt.subplots(2, len(PLACEMENTS), figsize=(4.2 * len(PLACEMENTS), 5.6), sharex=True)
    colors = {"ours/body": "tab:blue", "baseline/arm": "tab:orange", "baseline/body": "tab:green",
              "baseline/body-pose": "tab:red"}
    for k, placement in enumerate(PLACEMENTS):
        for key, tr in sorted(results["figures"][placement]["trajectories"].items()):
            axes[0][k].semilogy(tr["t_s"], [max(p, 1e-8) for p in tr["proximity"]], color=colors.get(key),
                                label=key)
            axes[1][k].plot(tr["t_s"], tr["quality_cost"], color=colors.get(key), label=key)
        axes[0][k].set_title(placement)
        axes[1][k].set_xlabel("t [s]")
        for row in (0, 1):
            axes[row][k].grid(True, alpha=0.3)
    axes[0][0].set_ylabel("proximity: W_map distance² to the map")
    axes[1][0].set_ylabel("quality (20), unweighted")
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)


def draw_shape(ax, shape, color):
    """A collision shape projected onto the world's x-y plane."""
    p = shape["p_W"]
    R = shape["R_W"]  # columns
    t = shape["type"]
    if t == "box":
        hx, hy, hz = (0.5 * v for v in shape["box_size"])
        corners = []
        for sx in (-1, 1):
            for sy in (-1, 1):
                for sz in (-1, 1):
                    corners.append([p[i] + sx * hx * R[0][i] + sy * hy * R[1][i] + sz * hz * R[2][i] for i in range(3)])
        edges = [(a, b) for a in range(8) for b in range(a + 1, 8) if bin(a ^ b).count("1") == 1]
        for a, b in edges:
            ax.plot([corners[a][0], corners[b][0]], [corners[a][1], corners[b][1]], color=color, linewidth=0.8)
    elif t in ("cylinder", "capsule"):
        h = 0.5 * shape["length"]
        a = [p[i] - h * R[2][i] for i in range(3)]
        b = [p[i] + h * R[2][i] for i in range(3)]
        ax.plot([a[0], b[0]], [a[1], b[1]], color=color, linewidth=2.5, solid_capstyle="round")
    elif t == "sphere":
        ax.add_patch(plt.Circle((p[0], p[1]), shape["radius"], fill=False, color=color))


def fig7_top(results, out):
    """Top view of the three placements with the grasp chosen by each pipeline (Fig. 7)."""
    fig, axes = plt.subplots(1, len(PLACEMENTS), figsize=(4.6 * len(PLACEMENTS), 4.6))
    colors = {"ours/body": "tab:blue", "baseline/arm": "tab:orange", "baseline/body": "tab:green",
              "baseline/body-pose": "tab:red"}
    for ax, placement in zip(axes, PLACEMENTS):
        f = results["figures"][placement]
        for shape in f["scene"]["shapes"]:
            body = shape["body"]
            if body.startswith("handle") or body == "basket":
                draw_shape(ax, shape, "saddlebrown")
            elif body.startswith("table"):
                draw_shape(ax, shape, "silver")
        for key, tr in sorted(f["trajectories"].items()):
            xs = [p[0] for p in tr["p_W_grasp"]]
            ys = [p[1] for p in tr["p_W_grasp"]]
            ax.plot(xs, ys, color=colors.get(key), linewidth=1, alpha=0.8)
            ax.plot(xs[-1], ys[-1], marker="o", color=colors.get(key), markersize=7,
                    label=f"{key}: grasp {tr['grasp_sample']}, q={tr['grasp_quality']:.3f}")
        for k, sole in enumerate(f["scene"]["p_W_soles"]):
            ax.plot(sole[0], sole[1], marker="s", color="black", markersize=6, label="feet (start)" if k == 0 else None)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x [m] (forward)")
        ax.set_ylabel("y [m] (left)")
        ax.set_title(placement)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=6, loc="lower left")
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)


def quantile(values, p):
    """Linear-interpolated quantile, as the bench's counters compute it."""
    if not values:
        return float("nan")
    v = sorted(values)
    at = p * (len(v) - 1)
    lo = int(math.floor(at))
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (at - lo) * (v[hi] - v[lo])


def PipelineName(method, group, arm_group=False):
    """'ours', or the baseline by its group: 'RRTConnect' (body; '(body)' where an arm group
    exists too), 'RRTConnect (arm)', 'RRTConnect (pose)' (the IK to the full palm pose)."""
    if method != "baseline":
        return method
    if group == "body-pose":
        return "RRTConnect (pose)"
    return f"RRTConnect ({group})" if arm_group else "RRTConnect"


def checked(ok):
    """The grasp check at the final posture over the successful runs: the median ε of the
    closed hand's contacts (0 without force closure) and how many hold."""
    if not ok or "check_epsilon" not in ok[0]:
        return "–"
    holds = sum(1 for r in ok if r["check_holds"])
    return f"{quantile([r['check_epsilon'] for r in ok], 0.5):.4f} ({holds}/{len(ok)})"


def results_table(results):
    """Ours against the baseline per placement, as a Markdown table. Times over every run,
    the path and grasp metrics as medians over the successful runs."""
    rows = ["| placement | pipeline | success | median ms | p95 ms | path length | peak jerk | "
            "min clearance mm | grasp quality | force closure | checked ε (holds) | foot drift mm | grasps tried | "
            "IK / RRT / simplify ms |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for placement in PLACEMENTS:
        methods = sorted({r["method"] for r in results["runs"] if r["method"].startswith("ours-")})
        for method, group in [("ours", "body")] + [(m, "body") for m in methods] + [
                ("baseline", "arm"), ("baseline", "body"), ("baseline", "body-pose")]:
            runs = [r for r in results["runs"]
                    if r.get("scenario", "paper-basket") == "paper-basket" and r["placement"] == placement
                    and r["method"] == method and r["group"] == group]
            if not runs:
                continue
            ok = [r for r in runs if r["success"]]
            times = [r["time_ms"] for r in runs]

            def med(key, scale=1.0):
                return quantile([scale * r[key] for r in ok], 0.5)

            name = PipelineName(method, group, arm_group=True)
            fc = sum(1 for r in ok if r["force_closure"])
            cells = [placement, name, f"{len(ok)}/{len(runs)}", f"{quantile(times, 0.5):.0f}",
                     f"{quantile(times, 0.95):.0f}"]
            if ok:
                cells += [f"{med('path_length'):.2f}", f"{med('peak_jerk'):.0f}", f"{med('min_clearance_m', 1e3):.2f}",
                          f"{med('quality'):.4f}", f"{fc}/{len(ok)}", checked(ok), f"{med('foot_drift_m', 1e3):.0f}"]
            else:
                cells += ["–"] * 7
            cells.append(f"{quantile([r['grasps_tried'] for r in runs], 0.5):.0f}" if method == "baseline" else "–")
            cells.append(" / ".join(f"{quantile([r[k] for r in runs], 0.5):.0f}" for k in ("ik_ms", "rrt_ms", "simplify_ms"))
                         if method == "baseline" else f"{quantile([r['ik_ms'] for r in runs], 0.5):.0f} (comfort)")
            rows.append("| " + " | ".join(cells) + " |")
    return "\n".join(rows) + "\n"


def arm7_table(results):
    """Ours against the baseline on the arm7 scenes, as a Markdown table, with the totals of
    each pipeline over all scenes at the end."""
    rows = ["| scene | pipeline | success | median ms | p95 ms | path length | peak jerk | "
            "min clearance mm | grasp quality | force closure | checked ε (holds) |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    arm7 = [r for r in results["runs"] if r.get("scenario", "").startswith("arm7-")]
    scenes = []
    for r in arm7:
        if (r["scenario"], r["placement"]) not in scenes:
            scenes.append((r["scenario"], r["placement"]))
    totals = {}
    for scenario, placement in scenes:
        for method, group in (("ours", "body"), ("baseline", "body"), ("baseline", "body-pose")):
            runs = [r for r in arm7 if r["scenario"] == scenario and r["placement"] == placement
                    and r["method"] == method and r["group"] == group]
            if not runs:
                continue
            ok = [r for r in runs if r["success"]]
            t = totals.setdefault((method, group), {"runs": 0, "ok": 0, "times": [], "fc": 0, "holds": 0})
            t["runs"] += len(runs)
            t["ok"] += len(ok)
            t["times"] += [r["time_ms"] for r in runs]
            t["fc"] += sum(1 for r in ok if r["force_closure"])
            t["holds"] += sum(1 for r in ok if r.get("check_holds"))
            times = [r["time_ms"] for r in runs]

            def med(key, scale=1.0):
                return quantile([scale * r[key] for r in ok], 0.5)

            cells = [f"{scenario[5:]} {placement}", PipelineName(method, group),
                     f"{len(ok)}/{len(runs)}", f"{quantile(times, 0.5):.0f}", f"{quantile(times, 0.95):.0f}"]
            if ok:
                fc = sum(1 for r in ok if r["force_closure"])
                cells += [f"{med('path_length'):.2f}", f"{med('peak_jerk'):.0f}", f"{med('min_clearance_m', 1e3):.2f}",
                          f"{med('quality'):.4f}", f"{fc}/{len(ok)}", checked(ok)]
            else:
                cells += ["–"] * 6
            rows.append("| " + " | ".join(cells) + " |")
    for (method, group), t in totals.items():
        rows.append(f"| all {len(scenes)} scenes | {PipelineName(method, group)} | "
                    f"{t['ok']}/{t['runs']} | {quantile(t['times'], 0.5):.0f} | {quantile(t['times'], 0.95):.0f} | "
                    f"| | | | {t['fc']}/{t['ok']} | {t['holds']}/{t['ok']} |")
    return "\n".join(rows) + "\n"


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--build", default="build", help="the build tree (holds bin/fluentgrasp)")
    parser.add_argument("--results", default="docs/figures/evaluation_results.json",
                        help="the results file of evaluation_bench")
    parser.add_argument("--out", default=os.path.dirname(os.path.abspath(__file__)), help="where the figures go")
    parser.add_argument("--format", default="svg", choices=["svg", "png"], help="figure file format")
    args = parser.parse_args()
    cli = os.path.join(args.build, "bin", "fluentgrasp")
    os.makedirs(args.out, exist_ok=True)

    plans = {p: run_json([cli, "plan", "--local", "--json", "--history", "--no-progress", "--placement", p])
             for p in PLACEMENTS}
    with open(os.path.join(args.out, "plans.json"), "w") as f:
        json.dump(plans, f)
    taskmap = run_json([cli, "taskmap", "show", "--json", "--list-samples", "--object", "basket"])
    with open(args.results) as f:
        results = json.load(f)

    table = os.path.join(args.out, "results_table.md")
    with open(table, "w") as f:
        f.write(results_table(results))
    print(results_table(results))
    made = [table]
    if any(r.get("scenario", "").startswith("arm7-") for r in results["runs"]):
        arm7 = os.path.join(args.out, "results_table_arm7.md")
        with open(arm7, "w") as f:
            f.write(arm7_table(results))
        print(arm7_table(results))
        made.append(arm7)
    for name, fn, data in [("fig6_costs", fig6_costs, plans), ("fig2_clusters", fig2_clusters, taskmap),
                           ("fig4_rotation", fig4_rotation, results), ("fig5_along", fig5_along, results),
                           ("fig7_top", fig7_top, results)]:
        path = os.path.join(args.out, f"{name}.{args.format}")
        fn(data, path)
        made.append(path)
    print("\n".join(made))


if __name__ == "__main__":
    main()
