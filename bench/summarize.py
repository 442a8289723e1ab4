#!/usr/bin/env python3
"""The benchmark's Markdown summary and plot tables, from its JSON results (bench/README.md).

    bench/summarize.py [--plot-data DIR] RESULTS

reads RESULTS/table1.json, fig8.json, fig13.json, fig16.json, throughput.json and costs.json
(bench_paper's measurements; batch.json, surface.json and preprocess.json too when present) and
writes RESULTS/summary.md. With --plot-data it also writes the tables bench/plots.gp draws into
DIR: blocks separated by two blank lines, each opening with a header line whose first column is
the block's title, and counts.gp saying how many. The C++ benchmarks only measure; everything
written for people is made here. Standard library only.
"""

import argparse
import json
import os
import sys

TABLE1_SURFACES = ["sphere", "ellipsoid", "hyperboloid", "torus"]
FIG13_SURFACES = ["sphere", "ellipsoid", "parabolic_cylinder", "hyperboloid", "torus"]
STEPS = ["h/2", "h/4", "h/8", "h/16"]


def num(v, digits=3):
    """v with `digits` significant digits (printf's %g)."""
    return "%.*g" % (digits, float(v))


def fixed(v, decimals):
    """v with `decimals` decimals (printf's %f)."""
    return "%.*f" % (decimals, float(v))


def plain(v):
    """v as printf's default %g (six significant digits)."""
    return "%g" % float(v)


def js(v):
    """v as it reads in the JSON file (an integer as an integer, a number in shortest form)."""
    return json.dumps(v)


def read(results, name):
    with open(os.path.join(results, name)) as f:
        return json.load(f)


def find_row(rows, surface, method, step):
    for r in rows:
        if r["surface"] == surface and r["method"] == method and r["step"] == step:
            return r
    raise KeyError("table1.json has no row %s %s %s" % (surface, method, step))


def header(t1, tp):
    machine = tp["machine"]
    quick = " **Quick smoke run: tiny workloads, numbers not meaningful.**" if tp["quick"] else ""
    w = t1["workload"]
    return ("# geotrace benchmark: the seed paper reproduced\n\n"
            "Command: `bench/run` (after a Release build; it builds if needed). Machine: %s, %s cores. Date: %s.%s\n\n"
            "Workload (Table 1): %s random vertices x %s directions, length sqrt 3; deviation from the true geodesic on "
            "%s of the directions per vertex. Definitions, scales and caveats: bench/README.md.\n\n"
            % (machine["cpu"], js(machine["cores"]), machine["date"], quick, js(w["seeds"]), js(w["directions"]),
               js(w["deviation_directions_per_seed"])))


def accuracy(t1, f13):
    rows = t1["rows"]

    def sequence(surface, key):
        values = [float(find_row(rows, surface, "png1", step)[key]) for step in STEPS]
        return values, ", ".join(num(v) for v in values)

    fifth_met = falling_met = 0
    table = ""
    for surface in TABLE1_SURFACES:
        fine = find_row(rows, surface, "png1", "h/16")
        flat = find_row(rows, surface, "straightest", "none")
        ratio = float(fine["deviation"]) / float(flat["deviation"])
        dev, dev_text = sequence(surface, "deviation")
        _, err_text = sequence(surface, "step_error")
        falling = dev[1] <= dev[0] and dev[2] <= dev[1] and dev[3] <= dev[2]
        fifth_met += ratio <= 0.2
        falling_met += falling
        floor = "-"
        for r in f13["rows"]:
            if r["surface"] == surface and r["level"] == 0:
                floor = num(r["surface_distance_mean"], 2) + " / " + num(r["surface_distance_max"], 2)
        table += "| %s | %s | %s | %s | %s | %s | %s | %s | %s |\n" % (
            surface, num(fine["deviation"]), num(flat["deviation"]), num(ratio, 2),
            "met" if ratio <= 0.2 else "**not met**", dev_text, "met" if falling else "**not met**", err_text, floor)
    return ("**Accuracy**: deviation at h/16 at most 1/5 of straightest's: %s (%d of 4 surfaces); deviation falling at "
            "every halving of the step: %s (%d of 4).\n\n"
            % ("met" if fifth_met == 4 else "**not met**", fifth_met, "met" if falling_met == 4 else "**not met**",
               falling_met)
            + "| surface | png1 h/16 | straightest | ratio | <= 1/5 | deviation h/2, h/4, h/8, h/16 | falling | "
              "step error h/2, h/4, h/8, h/16 | M-hat to S mean / max |\n|---|---|---|---|---|---|---|---|---|\n"
            + table
            + "\nDeviation: mean distance of the M-hat step points from the true geodesic of the smooth surface S. "
              "Step error: mean distance of the same points from the png1 path at step h/128 on the same M-hat (the "
              "tracer's own error in the step, on %s directions per vertex). Where the deviation stops falling it has "
              "reached M-hat's own distance from S (last column, Fig. 13(a)): no step can go below that, while the step "
              "error keeps falling.\n\n" % js(t1["workload"]["step_error_directions_per_seed"]))


def met(ok):
    return "met" if ok else "**not met**"


def family(r):
    """The Pareto plot's series of a Table 1 row: fixed steps, the automatic step, adaptive, straightest."""
    if r["method"] == "straightest":
        return "straightest"
    if r.get("control") == "automatic":
        return "auto"
    return "adaptive" if r["adaptive"] else "fixed"


def automatic_step(t1, costs=None):
    a = t1["automatic_step"]
    chosen = a["default_tolerance"]
    h16 = a["h16_sphere"]
    dev_ok = float(a["sphere_deviation"]) <= float(a["sphere_deviation_target"])
    time_ok = float(a["sphere_time_over_straightest"]) <= float(a["sphere_time_over_straightest_target"])
    torus_ok = float(a["torus_deviation_over_h16"]) <= float(a["torus_deviation_over_h16_target"])
    speedup_ok = float(h16["speedup_vs_baseline"]) >= float(h16["speedup_vs_baseline_target"])
    bound = float(a["torus_deviation_over_h16_target"])
    matches = sum(float(v["deviation_over_h16"]) <= bound for v in a["surfaces"].values())
    s = ("**Automatic step** (`%s`, the default tolerance; one thread, this run): on the sphere, mean deviation %s "
         "(at most %s: %s) at %s times straightest's time per path (at most %s: %s); on the 600-face torus, %s times "
         "the deviation at h/16 (at most %s: %s). Its deviation is within %s times h/16's on %d of 4 surfaces "
         "(whether `auto` can be the default `--step`).\n\n"
         % (chosen, num(a["sphere_deviation"]), plain(a["sphere_deviation_target"]), met(dev_ok),
            num(a["sphere_time_over_straightest"]), plain(a["sphere_time_over_straightest_target"]), met(time_ok),
            num(a["torus_deviation_over_h16"]), plain(bound), met(torus_ok), plain(bound), matches))
    s += ("| surface | auto deviation | h/16 deviation | ratio | auto us/path | h/16 us/path | straightest us/path | "
          "auto / straightest time | auto steps/path | h/16 steps/path | ratio to h/16 by tolerance |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|\n")
    for surface in TABLE1_SURFACES:
        v = a["surfaces"][surface]
        by_tol = ", ".join("%s: %s" % (k.replace("auto ", ""), num(x, 2))
                           for k, x in v["deviation_over_h16_by_tolerance"].items())
        s += "| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n" % (
            surface, num(v["deviation"]), num(v["deviation_h16"]), num(v["deviation_over_h16"], 3),
            num(v["us_per_path"]), num(v["us_per_path_h16"]), num(v["us_per_path_straightest"], 2),
            num(v["time_over_straightest"], 3), num(v["steps_per_path"]), num(v["steps_per_path_h16"]), by_tol)
    s += ("\n**The paper's workload at h/16** (the sphere, %s paths on one thread): %s us per path, %s s for the "
          "paper's 6000 paths against its %s s (x%s); at least %s times faster than before issue 13 (%s us per "
          "path): x%s, %s.\n\n"
          % (js(find_row(t1["rows"], "sphere", "png1", "h/16")["paths"]), num(h16["us_per_path"]),
             fixed(h16["time_s_paper_workload"], 3), plain(h16["paper_time_s"]), num(h16["speed_vs_paper"], 3),
             plain(h16["speedup_vs_baseline_target"]), plain(h16["baseline_us_per_path"]),
             num(h16["speedup_vs_baseline"], 3), met(speedup_ok)))
    if costs is not None and not speedup_ok:
        s += h16_floor(h16, float(find_row(t1["rows"], "sphere", "png1", "h/16")["steps_per_path"]), costs)
    return s


def h16_floor(h16, steps, costs):
    """Why the fixed step cannot be 3x faster: the patch evaluations each of its RK4 steps must make."""
    ev = costs["patch"]
    setup = next(float(p["ns"]) for p in costs["parts"] if p["part"] == "png1 path set-up")
    wanted_us = float(h16["baseline_us_per_path"]) / float(h16["speedup_vs_baseline_target"])
    # The least an RK4 step on the normal section evaluates: the shape operator at its two new
    # points (half step, end) and, for the end, one Jacobian (eval) and one residual (position).
    floor_ns = 2 * float(ev["shape_ns"]) + float(ev["eval_ns"]) + float(ev["position_ns"])
    floor_us = (steps * floor_ns + setup) / 1e3
    return ("The target needs at most %s us per path, %s ns per step over its %s steps. The patch evaluations a step "
            "cannot do without (the shape operator at its half step and its end, one Jacobian and one residual of "
            "the end's Newton solve) cost %s ns here, so even with nothing else (no projection, no polyline, no "
            "checks) a path costs %s us: at most x%s over the %s us before issue 13. Reaching x3 at this step needs a "
            "cheaper patch, not a cheaper tracer; at the same deviation the automatic step is the faster design.\n\n"
            % (num(wanted_us), fixed(1e3 * (wanted_us - setup / 1e3) / steps, 0), num(steps), fixed(floor_ns, 0),
               num(floor_us), num(float(h16["baseline_us_per_path"]) / floor_us, 3), plain(h16["baseline_us_per_path"])))


def pareto(t1):
    s = ("## Deviation against time per path (the Pareto front)\n\n"
         "Every png1 variant and straightest on Table 1's paths (one thread, the faster of %s runs); deviation from the "
         "true geodesic as in Table 1. Fixed steps h/2 .. h/16, the automatic step at tolerances 1e-4 h .. 1e-9 h, the "
         "paper's adaptive rule and straightest.\n\n"
         "| surface | variant | us/path | steps/path | deviation | deviation max | step error |\n"
         "|---|---|---|---|---|---|---|\n" % js(t1["workload"]["timing_runs"]))
    for surface in TABLE1_SURFACES:
        for r in t1["rows"]:
            if r["surface"] != surface:
                continue
            s += "| %s | %s | %s | %s | %s | %s | %s |\n" % (
                surface, r["step"] if r["method"] == "png1" else "straightest", num(r["us_per_path"]),
                num(r["steps_per_path"]), num(r["deviation"]), num(r["deviation_max"]),
                num(r["step_error"]) if "step_error" in r else "-")
    return s + "\n![Pareto front](pareto.png)\n\n"


def costs_table(costs):
    s = ("## What each part costs (ns, one thread)\n\n%s, %s paths; set-up: a path of length %s. The per-step "
         "figures are whole paths' time less the set-up, over their steps.\n\n"
         "| part | ns | per | measured as |\n|---|---|---|---|\n"
         % (costs["mesh"], js(costs["paths"]), plain(costs["setup_length"])))
    for p in costs["parts"]:
        s += "| %s | %s | %s | %s |\n" % (p["part"], fixed(p["ns"], 0), p["per"], p["how"])
    return s + "\n"


def speed(tp, costs):
    tr = tp["tracing"]
    x = float(tr["speed_vs_paper_per_core"])
    paper = float(tr["paper_steps_per_second"])
    s = ("**Speed** (at least 10x the paper per core): %s. The sphere at h/16, %s paths on one thread: %s s against the "
         "paper's %s s on one 2.83 GHz Core2 core, i.e. x%s (%s M steps/s per core here, %s M steps/s there for the "
         "same number of steps; the target needs %s). 2 threads: %s s (x%s)."
         % ("met" if x >= 10 else "**not met**", js(tr["paths"]), fixed(tr["time_s_1_thread"], 2),
            plain(tr["paper_time_s"]), num(x, 2), num(float(tr["steps_per_second_per_core"]) / 1e6), num(paper / 1e6),
            num(10 * paper / 1e6), fixed(tr["time_s_2_threads"], 2), num(tr["speedup_2_threads"], 3)))
    if costs is not None:
        ev = costs["patch"]
        bound = float(ev["steps_per_second_bound"])
        s += (" One patch evaluation costs %s ns (position), %s ns (with its tangent plane), %s ns (with the shape "
              "operator). An RK4 step needs the shape operator at two new points (its half step and its end), so no RK4 "
              "step at delta = h/16 can be cheaper than %s ns here: at most %s M steps/s per core, x%s the paper's, "
              "before any Newton iteration, projection or output. The 10x target needs %s ns per step: unreachable for "
              "fixed steps on these patches: it needs fewer, longer steps (the automatic step above)."
              % (fixed(ev["position_ns"], 0), fixed(ev["eval_ns"], 0), fixed(ev["shape_ns"], 0),
                 fixed(2 * float(ev["shape_ns"]), 0), num(bound / 1e6), num(bound / paper, 2),
                 fixed(1e9 / (10 * paper), 0)))
    s += "\n\n"
    largest = tp["preprocessing"]["rows"][-1]
    per_million = float(largest["make_model_s_per_million_faces"])
    s += ("**Preprocessing** (at most 1 s per million faces on %s cores): %s: %s s for %s faces (%s s per million).\n\n"
          % (js(tp["machine"]["cores"]), "met" if per_million <= 1.0 else "**not met**",
             fixed(largest["make_model_s"], 3), js(largest["faces"]), fixed(per_million, 3)))
    return s


def delta_l(t1):
    rows = t1["rows"]
    larger = cells = 0
    table = ""
    for surface in TABLE1_SURFACES:
        coarse = find_row(rows, surface, "png1", "h/2")
        fine = find_row(rows, surface, "png1", "h/16")
        paper_rows = [r for r in rows if r["surface"] == surface and "paper_delta_L" in r]
        surface_larger = sum(float(r["delta_L"]) > float(r["paper_delta_L"]) for r in paper_rows)
        larger += surface_larger
        cells += len(paper_rows)
        table += "| %s | %s | %s | %s / %s | %s | %s | %d of %d |\n" % (
            surface, num(coarse["delta_L"]), num(fine["delta_L"]), num(fine["delta_L_deviation_paths"]),
            num(fine["delta_L_parametric"]), num(coarse["paper_delta_L"]), num(fine["paper_delta_L"]), surface_larger,
            len(paper_rows))
    sphere = find_row(rows, "sphere", "png1", "h/16")
    return ("**delta_L beside the paper's**: ours is larger in %d of %d cells.\n\n" % (larger, cells)
            + "| surface | ours h/2 | ours h/16 | ours h/16, normal / parametric projection (deviation paths) | "
              "paper h/2 | paper h/16 | ours larger |\n|---|---|---|---|---|---|---|\n"
            + table
            + "\ndelta_L = |len(gamma) - len(gamma-hat)| measures the projection from M-hat onto the flat mesh M, not "
              "the tracer's error: len(gamma-hat) is the arc length L travelled on M-hat, and our gamma is the chain of "
              "the M-hat points' feet on M, joined straight in the unfolded faces, so it lies on M and its length "
              "differs from L by the metric distortion between M-hat and M. That depends on the mesh, not on the step "
              "or the projection: ours hardly moves from h/2 to h/16, the parametric projection (flat point at the same "
              "face coordinates, on %s directions per vertex) gives the same, and it falls as h^2 under refinement "
              "(Fig. 13). On the sphere the flat mesh lies inside the sphere, so any curve on M that follows a great "
              "circle is shorter, by about L times its mean depth below the sphere (the flat deviation is %s at h/16). "
              "The paper's %s at h/16 on the same mesh is below that floor, and its delta_L falls in proportion to the "
              "step, while the length of a curve on M that follows the M-hat geodesic tends to a fixed value as the "
              "step shrinks: it must measure the two lengths differently, in a way its text does not let us "
              "reconstruct. We keep the normal projection, which gives the deviations above, rather than tune it to "
              "win delta_L.\n\n"
              % (js(t1["workload"]["deviation_directions_per_seed"]), num(sphere["deviation_flat"]),
                 num(sphere["paper_delta_L"])))


def table1(t1):
    s = ("## Table 1\n\n| surface | V / F | h | step | delta_L | paper delta_L | time s (1 thread) | paper time s | "
         "M steps/s | deviation | deviation max | flat deviation | step error |\n"
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n")
    for r in t1["rows"]:
        png1 = r["method"] == "png1"
        if png1 and "paper_time_s" not in r:
            continue  # the automatic step: in the Pareto table
        s += "| %s | %s / %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n" % (
            r["surface"], js(r["vertices"]), js(r["faces"]), fixed(r["h"], 6), r["step"] if png1 else "straightest",
            num(r["delta_L"]) if png1 else "-", num(r["paper_delta_L"]) if png1 else "-", fixed(r["time_s"], 3),
            fixed(r["paper_time_s"], 3) if png1 else "-", num(float(r["steps_per_second"]) / 1e6) if png1 else "-",
            num(r["deviation"]), num(r["deviation_max"]), num(r["deviation_flat"]) if png1 else "-",
            num(r["step_error"]) if png1 else "-")
    return s + ("\nPaper's meshes: sphere 642 / 1280, h 0.150730; ellipsoid 382 / 760, h 0.467991; hyperboloid 465 / "
                "900, h 0.132355; torus 300 / 600, h 0.182588. Adaptive: the paper's rule (§6.3) from a base step h/2. "
                "Times: the faster of two runs. Straightest rows: time of the same paths on one thread; deviation of "
                "its points on M.\n\n")


def fig8(f8):
    w = f8["workload"]
    s = ("## Fig. 8: time against step length (one thread, real meshes in [-1,1]^3)\n\n"
         "Measured on %s vertices x %s directions per mesh (the faster of %s runs), time scaled to the paper's 6000 "
         "paths; the exponent is the fitted slope of log time against log step (the paper: -1).\n\n"
         "| mesh | F | h | h/2 | h/4 | h/8 | h/16 | time ~ step^ | M steps/s |\n|---|---|---|---|---|---|---|---|---|\n"
         % (js(w["seeds"]), js(w["directions"]), js(w["timing_runs"])))
    rows = f8["rows"]
    for i in range(0, len(rows) - 3, 4):
        r = rows[i]
        s += "| %s | %s | %s" % (r["mesh"], js(r["faces"]), num(r["h"]))
        steps = secs = 0.0
        for k in range(4):
            s += " | %s s" % fixed(rows[i + k]["time_s_per_6000_paths"], 2)
            steps += float(rows[i + k]["steps"])
            secs += float(rows[i + k]["time_s"])
        s += " | %s | %s |\n" % (num(f8["time_exponent_in_step"][r["mesh"]], 3), num(steps / secs / 1e6))
    return s + "\n![Fig. 8](fig8.png)\n\n"


def fig13(f13):
    s = ("## Fig. 13: convergence under refinement (step h/16)\n\n"
         "| surface | levels (F) | gap area | order | delta_L | order | M-hat to S (max) | order | deviation | order | "
         "straightest deviation | order |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n")
    columns = ["gap_area", "delta_L", "surface_distance_max", "deviation", "deviation_straightest"]
    for name in FIG13_SURFACES:
        o = f13["orders"][name]
        rows = [r for r in f13["rows"] if r["surface"] == name]
        cells = [", ".join(str(int(r["faces"])) for r in rows)]
        for key in columns:
            cells += [", ".join(num(r[key], 2) for r in rows), num(o[key], 2)]
        s += "| " + name + " | " + " | ".join(cells) + " |\n"
    w = f13["workload"]
    return s + ("\nOrders: least-squares slopes of log(metric) against log(h). Gap area and delta_L per path (mean over "
                "%s x %s paths); deviation of gamma-hat from the true geodesic on %s directions per vertex.\n\n"
                "![Fig. 13 gap area](fig13_gap.png)\n![Fig. 13 delta_L](fig13_dl.png)\n\n"
                % (js(w["seeds"]), js(w["directions"]), js(w["deviation_directions_per_seed"])))


def fig16(f16):
    s = ("## Fig. 16: gap area to the true geodesic on the 600-face torus (length %s)\n\n"
         "| geodesic | png1 h/2 | png1 h/4 | png1 h/8 | png1 h/16 | png1 h/16 on M-hat | straightest |\n"
         "|---|---|---|---|---|---|---|\n" % js(f16["length"]))
    for g in f16["geodesics"]:
        s += "| v%s at %s deg" % (js(g["vertex"]), js(g["angle_degrees"]))
        for k in (0, 2, 4, 6, 7, 8):
            s += " | " + num(g["curves"][k]["gap_area"])
        s += " |\n"
    return s + "\n![Fig. 16](fig16.png)\n\n"


def throughput(tp):
    tr = tp["tracing"]
    s = ("## Throughput and preprocessing\n\n"
         "Tracing (sphere, h/16): %s paths/s on 1 thread, %s on 2; %s M RK4 steps/s per core (%s over all Table 1 "
         "rows).\n\n" % (num(tr["paths_per_second_1_thread"], 4), num(tr["paths_per_second_2_threads"], 4),
                         num(float(tr["steps_per_second_per_core"]) / 1e6),
                         num(float(tr["steps_per_second_per_core_all_table1_rows"]) / 1e6))
         + "| mesh | faces | make_model s | s per M faces | mesh s | normals s | surface s | BVH s | bytes/face |\n"
           "|---|---|---|---|---|---|---|---|---|\n")
    for r in tp["preprocessing"]["rows"]:
        s += "| %s | %s | %s | %s | %s | %s | %s | %s | %s |\n" % (
            r["mesh"], js(r["faces"]), num(r["make_model_s"]), num(r["make_model_s_per_million_faces"]),
            num(r["mesh_s"]), num(r["normals_s"]), num(r["surface_s"]), num(r["bvh_s"]), fixed(r["bytes_per_face"], 0))
    growth = tp["preprocessing"]["growth"]
    return s + ("\nGrowth (from %s faces up): time ~ F^%s, memory ~ F^%s.\n"
                % (fixed(growth["fitted_from_faces"], 0), num(growth["time_exponent"], 3),
                   num(growth["memory_exponent"], 3)))


def other_benchmarks(results):
    s = ""
    if os.path.exists(os.path.join(results, "batch.json")):
        b = read(results, "batch.json")
        s += "\n## bench_batch (batch.json)\n\n| mesh | steps | 1 thread s | 2 threads s | speedup |\n|---|---|---|---|---|\n"
        for r in b["rows"]:
            s += "| %s | %s | %s | %s | %s |\n" % (r["mesh"], js(r["steps"]), fixed(r["time_s_1_thread"], 2),
                                                 fixed(r["time_s_2_threads"], 2), num(r["speedup_2_threads"]))
        m = b["memory"]
        s += "\nPeak memory: %s MiB after 10k paths, %s MiB after 1M.\n" % (
            num(m["peak_rss_mib_after_10k_paths"]), num(m["peak_rss_mib_after_1m_paths"]))
    if os.path.exists(os.path.join(results, "surface.json")):
        b = read(results, "surface.json")
        s += "\n## bench_surface (surface.json)\n\n| mesh | faces | us/face (1 thread) | speedup | bytes/face |\n|---|---|---|---|---|\n"
        for r in b["rows"]:
            s += "| %s | %s | %s | %s | %s |\n" % (r["mesh"], js(r["faces"]), num(r["build_us_per_face_1_thread"]),
                                                 num(r["speedup"]), js(r["bytes_per_face"]))
    if os.path.exists(os.path.join(results, "preprocess.json")):
        b = read(results, "preprocess.json")
        s += ("\n## bench_preprocess (preprocess.json)\n\n%s, %s faces. `make_model` on the soup in memory: %s s "
              "(%s s per million faces; target %s).\n\n| file | MB | `geotrace info` s | CPU s | peak MB |"
              % (b["mesh"], js(b["faces"]), fixed(b["make_model"]["make_model_s"], 3),
                 fixed(b["make_model"]["make_model_s_per_million_faces"], 3),
                 num(b["target_make_model_s_per_million_faces"])))
        phases = ["read", "parse", "checks", "build", "mesh_checks", "normals", "surface", "bvh"]  # load_model's order
        s += "".join(" %s s |" % p for p in phases) + "\n|---|---|---|---|---|" + "---|" * len(phases) + "\n"
        for f in b["files"]:
            s += "| %s | %s | %s | %s | %s |" % (f["file"], fixed(f["bytes"] / 1e6, 1), fixed(f["info_wall_s"], 2),
                                                fixed(f["info_cpu_s"], 2), fixed(f["info_max_resident_bytes"] / 1e6, 0))
            s += "".join(" %s |" % fixed(f["phases"][p]["seconds"], 3) for p in phases) + "\n"
        s += "\nTargets: `geotrace info` at most %s s and %s MB.\n" % (
            num(b["target_info_s"]), fixed(b["target_info_resident_bytes"] / 1e6, 0))
    if os.path.exists(os.path.join(results, "output.json")):
        b = read(results, "output.json")
        s += ("\n## bench_batch --output (output.json)\n\n%s; %s paths, best of %s, load average %s before, %s after."
              "\n\n| format | bytes/path | 1 thread s | 2 threads s | speedup (target 1.9 for csv) | format s (1 thread) "
              "| serial write s | same bytes |\n|---|---|---|---|---|---|---|---|\n"
              % (b["benchmark"], js(b["rows"][0]["paths"]), js(b["best_of"]), num(b["load_average_before"]),
                 num(b["load_average_after"])))
        for r in b["rows"]:
            s += "| %s | %s | %s | %s | %s | %s | %s | %s |\n" % (
                r["format"], js(round(r["bytes_per_path"])), fixed(r["time_s_1_thread"], 2), fixed(r["time_s_2_threads"], 2),
                num(r["speedup_2_threads"]), fixed(r["format_s_1_thread"], 2), fixed(r["serial_write_s_1_thread"], 2),
                "yes" if r["same_bytes_on_1_and_2_threads"] else "NO")
    if os.path.exists(os.path.join(results, "normals.json")):
        b = read(results, "normals.json")
        s += ("\n## bench_normals (normals.json)\n\nMean distance of M-hat from the smooth surface (7 points per face) "
              "over exact, Voronoi and fitted normals.\n\n| mesh | faces | exact | Voronoi | fitted | fitted / exact "
              "| fallbacks |\n|---|---|---|---|---|---|---|\n")
        for r in b["accuracy"]:
            s += "| %s | %s | %s | %s | %s | %s | %s |\n" % (r["mesh"], js(r["faces"]), num(r["exact"]), num(r["voronoi"]),
                                                        num(r["fitted"]), num(r["fitted_over_exact"]), js(r["fit_fallbacks"]))
        d = b["sphere_h16_deviation"]
        s += ("\nBare 642-vertex sphere, the paper's workload at h/16: mean deviation from the great circles %s (exact "
              "normals %s, Voronoi %s; target %s).\n" % (num(d["fitted"]), num(d["exact"]), num(d["voronoi"]),
                                                         num(d["target_fitted"])))
        c = b["cost"]
        s += ("\nCost on the %s (%s faces): Voronoi %s s on 1 thread, %s s on 2; fitted %s s on 1, %s s on 2 (target %s s "
              "on 2).\n" % (c["mesh"], js(c["faces"]), fixed(c["voronoi_s_1_thread"], 3), fixed(c["voronoi_s_2_threads"], 3),
                            fixed(c["fitted_s_1_thread"], 3), fixed(c["fitted_s_2_threads"], 3),
                            num(c["target_fitted_s_2_threads"])))
        s += ("\n| real mesh | vertices | mean / p99 / max turn from Voronoi (deg) | fit fallbacks (crease, folded, "
              "deviates) | fallback steps Voronoi, fitted | mean end-point gap (h) |\n|---|---|---|---|---|---|\n")
        for r in b["real_meshes"]:
            if "error" in r:
                s += "| %s | %s | | | | |\n" % (r["mesh"], r["error"])
                continue
            f = r["fit_fallback_reasons"]
            s += "| %s | %s | %s / %s / %s | %s (%s, %s, %s) | %s, %s | %s |\n" % (
                r["mesh"], js(r["vertices"]), fixed(r["angle_mean_deg"], 2), fixed(r["angle_p99_deg"], 1),
                fixed(r["angle_max_deg"], 1), js(r["fit_fallbacks"]), js(f["crease"]), js(f["folded"]), js(f["deviates"]),
                js(r["fallback_steps_voronoi"]), js(r["fallback_steps_fitted"]), fixed(r["mean_end_gap_h"], 3))
    if os.path.exists(os.path.join(results, "python.json")):
        b = read(results, "python.json")
        s += ("\n## bench_python.py (python.json)\n\n%s; best of %s, load average %s.\n\n| call | method | step | threads "
              "| paths/s | s | batch / loop | 2 threads / 1 |\n|---|---|---|---|---|---|---|---|\n"
              % (b["benchmark"], js(b["best_of"]), num(b["load_average"])))
        for r in b["rows"]:
            s += "| %s | %s | %s | %s | %s | %s | %s | %s |\n" % (
                r["api"], r["method"], r["step"], js(r["threads"]), js(round(r["paths_per_s"])), fixed(r["time_s"], 3),
                num(r["batch_over_loop"]) if "batch_over_loop" in r else "",
                num(r["speedup_2_threads"]) if "speedup_2_threads" in r else "")
    return s


def summary(results):
    t1, f8, f13, f16, tp, costs = (read(results, n + ".json")
                                   for n in ("table1", "fig8", "fig13", "fig16", "throughput", "costs"))
    return (header(t1, tp) + "## Targets\n\n" + accuracy(t1, f13) + automatic_step(t1, costs) + speed(tp, costs)
            + delta_l(t1) + table1(t1) + pareto(t1) + costs_table(costs) + fig8(f8) + fig13(f13) + fig16(f16)
            + throughput(tp) + other_benchmarks(results))


def blocks(parts):
    return "\n\n".join(parts)


PARETO_FAMILIES = ["fixed", "auto", "adaptive", "straightest"]


def pareto_blocks(t1):
    """Per surface, one block per family (PARETO_FAMILIES order): us/path, deviation, the variant's name."""
    out = []
    for surface in TABLE1_SURFACES:
        for fam in PARETO_FAMILIES:
            title = {"fixed": "fixed h/2 .. h/16", "auto": "auto 1e-4h .. 1e-9h"}.get(fam, fam)
            block = '"%s" deviation name\n' % title
            for r in t1["rows"]:
                if r["surface"] == surface and family(r) == fam:
                    name = r["step"].replace("auto ", "") if fam in ("fixed", "auto") else ""
                    block += '%s %s "%s"\n' % (plain(r["us_per_path"]), plain(r["deviation"]), name)
            out.append(block)
    return out


def plot_data(results, data_dir):
    os.makedirs(data_dir, exist_ok=True)
    f8, f13, f16, t1 = (read(results, n + ".json") for n in ("fig8", "fig13", "fig16", "table1"))
    write(data_dir, "pareto.dat", blocks(pareto_blocks(t1)))
    fig8_blocks, mesh = [], None
    for r in f8["rows"]:
        if r["mesh"] != mesh:
            mesh = r["mesh"]
            fig8_blocks.append('"%s (%d F)" time\n' % (mesh, r["faces"]))
        fig8_blocks[-1] += "%s %s\n" % (plain(r["step_length"]), plain(r["time_s_per_6000_paths"]))
    write(data_dir, "fig8.dat", blocks(fig8_blocks))
    fig13_blocks = []
    for name in FIG13_SURFACES:
        o = f13["orders"][name]
        block = '"%s (order %s)" "%s (order %s)"\n' % (name, num(o["gap_area"], 2), name, num(o["delta_L"], 2))
        for r in f13["rows"]:
            if r["surface"] == name:
                block += "%s %s %s\n" % (plain(r["h"]), plain(r["gap_area"]), plain(r["delta_L"]))
        fig13_blocks.append(block)
    write(data_dir, "fig13.dat", blocks(fig13_blocks))
    geodesics = f16["geodesics"]
    for g, geodesic in enumerate(geodesics):
        curves = []
        for c in geodesic["curves"]:
            title = "straightest" if c["method"] == "straightest" else "png1 %s on %s" % (c["step"], c["on"])
            curves.append('"%s" gap\n' % title + "".join("%s %s\n" % (plain(p[0]), plain(p[1])) for p in c["profile"]))
        write(data_dir, "fig16_%d.dat" % g, blocks(curves))
    titles = ", ".join('"from vertex %s at %s degrees"' % (js(g["vertex"]), plain(g["angle_degrees"])) for g in geodesics)
    pareto_titles = ", ".join('"%s (%s F, h %s)"' % (s, js(find_row(t1["rows"], s, "png1", "h/16")["faces"]),
                                                     num(find_row(t1["rows"], s, "png1", "h/16")["h"], 4))
                              for s in TABLE1_SURFACES)
    write(data_dir, "counts.gp", "fig8_blocks = %d\nfig13_blocks = %d\nfig16_geodesics = %d\nfig16_curves = %d\n"
          "array fig16_titles[%d] = [%s]\npareto_surfaces = %d\npareto_families = %d\narray pareto_titles[%d] = [%s]\n"
          % (len(fig8_blocks), len(f13["orders"]), len(geodesics), len(geodesics[0]["curves"]), len(geodesics), titles,
             len(TABLE1_SURFACES), len(PARETO_FAMILIES), len(TABLE1_SURFACES), pareto_titles))


def write(folder, name, text):
    with open(os.path.join(folder, name), "w") as f:
        f.write(text)


def main():
    parser = argparse.ArgumentParser(description="summary.md and plot tables from the benchmark's JSON results")
    parser.add_argument("results", help="the folder of the JSON results (bench/results); summary.md is written there")
    parser.add_argument("--plot-data", metavar="DIR", help="also write the tables bench/plots.gp reads into DIR")
    args = parser.parse_args()
    try:
        write(args.results, "summary.md", summary(args.results))
        print("wrote " + os.path.join(args.results, "summary.md"))
        if args.plot_data:
            plot_data(args.results, args.plot_data)
    except (OSError, KeyError, ValueError, IndexError) as e:
        print("bench/summarize.py: %s" % e, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
