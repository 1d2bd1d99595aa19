"""Turning the results (a JSON-ready dict) into markdown tables for stdout and bench.md."""

from __future__ import annotations

import itertools
from typing import Any

Results = dict[str, Any]


def number(value: float | None, unit: str = "") -> str:
    """A figure with about three significant digits; '-' when missing."""
    if value is None:
        return "-"
    if value >= 100:
        text = f"{value:.0f}"
    elif value >= 10:
        text = f"{value:.1f}"
    else:
        text = f"{value:.2f}"
    return text + unit


def ratio(value: float | None) -> str:
    """A ratio theirs / ours, e.g. '2.31x'; '-' when missing."""
    return "-" if value is None else f"{value:.2f}x"


def scientific(value: float | None) -> str:
    """A small difference such as '3.1e-16'; '-' when missing."""
    return "-" if value is None else f"{value:.1e}"


def _table(header: list[str], rows: list[list[str]]) -> list[str]:
    """A markdown table."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return lines


def robot_table(robot: str, entry: Results) -> list[str]:
    """Every function of one robot: ops, C ns at each setting, instructions, numpy, CasADi."""
    flags = entry["flag_labels"]
    with_casadi = any("casadi" in f for f in entry["functions"].values())
    header = ["function", "ops", *(f"C {label} ns" for label in flags.values()), "instr/call"]
    header += ["numpy 1 sample µs", "numpy batch ns/sample"]
    if with_casadi:
        header += ["CasADi codegen -O2 ns", "÷ ours", "CasADi instr", "÷ ours"]
    rows = []
    for name, f in entry["functions"].items():
        row = [name, str(f["ops"]["total"]), *(number(f["c_ns"].get(s)) for s in flags)]
        row += [number(f.get("instructions")), number(f.get("numpy_single_us"))]
        row.append(number(f.get("numpy_batch_ns_per_sample")))
        if with_casadi:
            c = f.get("casadi") or {}
            row += [number(c.get("ns")), ratio(c.get("ratio_ns"))]
            row += [number(c.get("instructions")), ratio(c.get("ratio_instructions"))]
        rows.append(row)
    return [f"## {robot}", "", *_table(header, rows), ""]


def pinocchio_table(robot: str, entry: Results) -> list[str]:
    """Our functions next to the Pinocchio algorithms computing the same quantity."""
    pin = entry.get("pinocchio")
    if not pin:
        return []
    flags = entry["flag_labels"]
    header = ["function", "Pinocchio", "max rel diff", "ops"]
    for label in flags.values():
        header += [f"ours {label} ns", f"Pinocchio {label} ns", "÷ ours"]
    header += ["ours instr", "Pinocchio instr", "÷ ours"]
    rows = []
    for name, p in pin["rows"].items():
        ours = entry["functions"][name]
        row = [name, p["algorithm"], scientific(p["max_rel_diff"]), str(ours["ops"]["total"])]
        if not p["agrees"]:
            rows.append([*row, "disagrees beyond 1e-9: not compared"])
            continue
        for slug in flags:
            row += [number(ours["c_ns"].get(slug)), number(p["ns"].get(slug))]
            row.append(ratio(p["ratio_ns"].get(slug)))
        row += [number(ours.get("instructions")), number(p.get("instructions"))]
        row.append(ratio(p.get("ratio_instructions")))
        rows.append(row)
    title = f"### {robot} vs Pinocchio {pin['version']} (C++, header-only, same flags)"
    return [title, "", *_table(header, rows), ""]


def hook_table(robot: str, entry: Results) -> list[str]:
    """Instructions per call with examples/c/poly_sincos.c on the SINCOS hook next to the
    default libm build, and Pinocchio's ratios to both (where it computes the same)."""
    functions = {n: f for n, f in entry["functions"].items() if "instructions_poly_sincos" in f}
    if not functions:
        return []
    pin_rows = (entry.get("pinocchio") or {}).get("rows", {})
    header = ["function", "ours instr (libm)", "ours instr (poly_sincos)", "saved"]
    header += ["Pinocchio instr", "÷ ours (libm)", "÷ ours (poly_sincos)"]
    rows = []
    for name, f in functions.items():
        libm, poly = f.get("instructions"), f["instructions_poly_sincos"]
        row = [name, number(libm), number(poly), ratio(_over(libm, poly))]
        p = pin_rows.get(name)
        if p and p["agrees"]:
            row += [number(p.get("instructions")), ratio(p.get("ratio_instructions"))]
            row.append(ratio(p.get("ratio_instructions_poly_sincos")))
        else:
            row += ["-", "-", "-"]
        rows.append(row)
    title = f"### {robot} with examples/c/poly_sincos.c on the SINCOS hook (-O2, callgrind)"
    return [title, "", *_table(header, rows), ""]


# the separate calls that give what model gives: inverse_dynamics(q, qd, 0) is h + G
SEPARATE_CALLS = ("fk", "jacobian0", "mass_matrix", "gravity", "inverse_dynamics")


def control_cycle_table(robot: str, entry: Results) -> list[str]:
    """One control cycle: the model function against the sum of the separate calls and
    against Pinocchio's computeAllTerms (with the tool frame's pose and Jacobian)."""
    functions = entry["functions"]
    if "model" not in functions or any(name not in functions for name in SEPARATE_CALLS):
        return []
    slug = next(iter(entry["flag_labels"]))
    label = entry["flag_labels"][slug]
    model = functions["model"]

    def figures(f: Results) -> tuple[float | None, float | None]:
        return f["c_ns"].get(slug), f.get("instructions")

    parts = [figures(functions[name]) for name in SEPARATE_CALLS]
    summed = (
        None if any(ns is None for ns, _ in parts) else sum(ns for ns, _ in parts if ns),
        None if any(i is None for _, i in parts) else sum(i for _, i in parts if i),
    )
    ours = figures(model)
    rows = [
        ["model (one call)", str(model["ops"]["total"]), number(ours[0]), number(ours[1]), "1x"],
        [
            " + ".join(SEPARATE_CALLS),
            str(sum(functions[name]["ops"]["total"] for name in SEPARATE_CALLS)),
            number(summed[0]),
            number(summed[1]),
            ratio(_over(summed[1], ours[1])),
        ],
    ]
    pin = (entry.get("pinocchio") or {}).get("rows", {}).get("model")
    if pin and pin["agrees"]:
        rows.append(
            [
                f"Pinocchio {pin['algorithm']}",
                "-",
                number(pin["ns"].get(slug)),
                number(pin.get("instructions")),
                ratio(_over(pin.get("instructions"), ours[1])),
            ]
        )
    header = ["one control cycle", "ops", f"C {label} ns", "instr/call", "instr ÷ model"]
    return [f"### {robot}: one control cycle (T, J, A, h, G)", "", *_table(header, rows), ""]


def _over(value: float | None, base: float | None) -> float | None:
    return None if value is None or not base else value / base


def generation_table(results: Results) -> list[str]:
    """Wall time and peak RSS of generating each robot."""
    rows = [
        [robot, number(g["wall_s"], " s"), number(g["peak_rss_mib"], " MiB")]
        for robot, entry in results["robots"].items()
        if (g := entry.get("generation"))
    ]
    if not rows:
        return []
    header = ["robot", "generation wall time", "peak RSS"]
    return ["## Generation (`python -m derive ROBOT --out TMP`)", "", *_table(header, rows), ""]


def scaling_table(results: Results) -> list[str]:
    """Op counts and generation time of random n-joint chains, and the inverse dynamics'
    straight-line fit in n."""
    sc = results.get("scaling")
    if not sc:
        return []
    functions = sc["functions"]
    points = sc["points"]
    added = [None] + [
        b["ops"]["inverse_dynamics"] - a["ops"]["inverse_dynamics"]
        for a, b in itertools.pairwise(points)
    ]
    rows = [
        [
            str(p["n"]),
            p["joints"],
            *(str(p["ops"][f]) for f in functions),
            "-" if more is None else str(more),
            number(p["wall_s"], " s"),
            number(p["peak_rss_mib"], " MiB"),
        ]
        for p, more in zip(points, added, strict=True)
    ]
    header = ["n", "joints", *functions, "ID ops added", "generation", "peak RSS"]
    fit = sc["inverse_dynamics_fit"]
    orders = sc.get("growth_orders", {})
    order_rows = [[name, f"{k:.2f}"] for name, k in orders.items()]
    return [
        f"## Scaling: fully general serial chains (seed {sc['seed']}, "
        f"`--only {','.join(functions)}`)",
        "",
        *_table(header, rows),
        "",
        f"Each added joint costs inverse_dynamics at most {fit['max_added']:.0f} ops "
        f"(mean {fit['mean_added_first_half']:.0f} over the first half of the rows, "
        f"{fit['mean_added_second_half']:.0f} over the second): bounded, as Newton-Euler's "
        "work per link is, so its count grows linearly in n; mass_matrix grows with its n² "
        "entries."
        + (" Growth order k of ops ~ n^k (log-log least squares, n >= 4):" if order_rows else ""),
        "",
        *([*_table(["function", "k"], order_rows), ""] if order_rows else []),
    ]


def urdf_survey_table(results: Results) -> list[str]:
    """What `dhgen generate FILE` makes of every URDF of example-robot-data."""
    survey = results.get("urdf_survey")
    if not survey:
        return []
    rows = []
    for e in survey["entries"]:
        if e["refused"]:
            outcome = e["refused"].replace("|", "/")
        else:
            kind = "tree" if e["tree"] else "chain"
            outcome = f"{e['joints']} joints, {kind}, {e['snaps']} snapped, {e['warnings']} warned"
        if e["failed"]:
            generation = f"FAILED: {e['failed']}".replace("|", "/")
        elif e["wall_s"] is not None:
            generation = f"{number(e['wall_s'], ' s')}, {number(e['peak_rss_mib'], ' MiB')}"
        else:
            generation = ""
        rows.append([e["file"], outcome, generation])
    limit = survey["generated_up_to_joints"]
    generated = (
        f"; each file of at most {limit} joints generated with every function, one at a time"
        if limit
        else " (`--urdf-generate` generates the small ones too)"
    )
    return [
        "## example-robot-data's URDFs as shipped (`dhgen generate FILE`, no options)",
        "",
        f"What the loader makes of each{generated}.",
        "",
        *_table(["file", "model or refusal", "generation"], rows),
        "",
    ]


# TRAC-IK's published solve rates and mean times (traclabs/trac_ik README.md, "IK success and
# average speed as of TRAC-IK tag v1.5.1"): robot -> (their chain, solve rate %, mean ms)
TRAC_IK_PUBLISHED = {
    "ur5": ("UR5", 99.17, 0.37),
    "panda": ("Franka Emika Panda", 99.88, 0.37),
    "iiwa14": ("KUKA LBR iiwa 14 R820", 99.92, 0.28),
    "jaco6": ("Jaco2", 99.92, 0.35),
}


def ik_solve_table(results: Results) -> list[str]:
    """ik_solve's solve rates, instructions and time per solve, and ikpy's beside them."""
    ik = results.get("ik_solve")
    if not ik:
        return []
    rows = []
    for robot, r in ik.items():
        py = r["ikpy"] or {"solved": 0, "poses": 0, "mean_us": None}
        rows.append(
            [
                robot,
                str(r["n"]),
                f"{100 * r['solved_offset'] / r['poses']:.2f}%",
                f"{100 * r['solved_home'] / r['poses']:.2f}%",
                number(r["instructions"]),
                number(r["mean_us"], " µs"),
                f"{100 * py['solved'] / py['poses']:.1f}% of {py['poses']}" if py["poses"] else "-",
                number(py["mean_us"], " µs"),
                ratio(_over(py["mean_us"], r["mean_us"])),
            ]
        )
    header = [
        "robot",
        "n",
        "solved, seed 0.5 rad away",
        "solved, from home",
        "instructions per solve",
        "time per solve",
        "ikpy solved (0.5 rad)",
        "ikpy time per solve",
        "ikpy / ours",
        "TRAC-IK published: solved, mean time",
    ]
    for row in rows:
        published = TRAC_IK_PUBLISHED.get(row[0])
        row.append(f"{published[1]:.2f}%, {published[2]} ms ({published[0]})" if published else "-")
    first = next(iter(ik.values()))
    return [
        f"## ik_solve: {first['poses']} reachable poses per robot (C double, -O2)",
        "",
        *_table(header, rows),
        "",
        "Solved: status OK, within the joint limits, and the reference fk of q is the target to "
        "1e-9 m and rad (ikpy: to 1e-6, as its least-squares stopping rule allows). "
        "Instructions under callgrind over the first poses, seeded 0.5 rad away. TRAC-IK: the "
        "figures its README publishes for v1.5.1 (10,000 random reachable configurations, "
        "seeded midway between the joint limits, 1e-5 tolerance, 5 ms timeout, on its "
        "authors' machine), for the same arm or its nearest kin; not measured here.",
        "",
    ]


def cortex_m4_table(results: Results) -> list[str]:
    """Flash and stack bytes per function of the float C on a Cortex-M4F, and the QEMU check."""
    m4 = results.get("cortex_m4")
    if not m4:
        return []
    counted = m4.get("instructions", {})
    libm, poly = counted.get("libm", {}), counted.get("poly_sincos", {})
    rows = [
        [name]
        + [number(f[opt][key]) for opt in ("-O2", "-Os") for key in ("flash", "stack")]
        + [number(libm.get(name)), number(poly.get(name))]
        for name, f in m4["functions"].items()
    ]
    header = ["function", "flash -O2", "stack -O2", "flash -Os", "stack -Os"]
    header += ["instr -O2 (QEMU)", "instr -O2, poly_sincos"]
    total = m4["total_flash"]
    worst = max(m4["qemu"]["errors"].values())
    verdict = "passed" if m4["qemu"]["passed"] else "FAILED"
    lines = [
        f"## {m4['robot']} on a Cortex-M4F (float, bytes; {m4['compiler']})",
        "",
        *_table(header, rows),
        "",
        f"Whole library: {total['-O2']} B of flash at -O2, {total['-Os']} B at -Os. QEMU "
        f"(mps2-an386) check {verdict}: {m4['qemu']['samples']} inputs, worst error "
        f"{worst:.1e} against the host's double results.",
    ]
    hooked = m4.get("qemu_poly_sincos")
    if hooked:
        lines.append(
            f"With examples/c/poly_sincos.c on the SINCOS hook ({m4['poly_sincosf_flash']} B "
            f"for poly_sincosf): {'passed' if hooked['passed'] else 'FAILED'}, worst error "
            f"{max(hooked['errors'].values()):.1e}."
        )
    ilqr = m4.get("ilqr")
    if ilqr:
        lines.append(
            f"examples/c/ilqr (float, -O2): {ilqr['iterations']} iterations, "
            f"{number(ilqr['instructions_per_iteration'])} instructions per iteration "
            f"(75 step_derivatives, the backward pass, the line search's rollouts); target "
            f"{'reached' if ilqr['reached'] else 'MISSED'}."
        )
    if libm:
        lines.append(
            "Instructions per call: QEMU -icount (one per virtual nanosecond) read through "
            "SysTick and calibrated by a loop of known length, for the functions of the check "
            "program; a proxy for cycles."
        )
    return [*lines, ""]


def machine_lines(results: Results) -> list[str]:
    """Where and how the figures were measured."""
    m = results["machine"]
    s = results["settings"]
    return [
        f"Measured {m['date']} on {m['cpu']} ({m['cores']} cores), {m['compiler']}, "
        f"Python {m['python']}, numpy {m['numpy']}, CasADi {m['casadi']}; load average "
        f"{m['load_start']} at the start, {m['load_end']} at the end.",
        f"C timing: median of {s['reps']} loops of about {s['target_ms']} ms over "
        f"{s['pool']} random in-limit inputs; instructions: callgrind, "
        f"({s['callgrind_long']} - {s['callgrind_short']} calls) difference, -O2.",
        "",
    ]


def markdown(results: Results) -> str:
    """The whole bench.md."""
    lines = ["# dhgen benchmark", "", *machine_lines(results)]
    for robot, entry in results["robots"].items():
        lines += robot_table(robot, entry)
        lines += pinocchio_table(robot, entry)
        lines += hook_table(robot, entry)
        lines += control_cycle_table(robot, entry)
        lines += [f"- {note}" for note in entry.get("notes", [])]
        if entry.get("notes"):
            lines.append("")
    lines += generation_table(results)
    lines += scaling_table(results)
    lines += urdf_survey_table(results)
    lines += ik_solve_table(results)
    lines += cortex_m4_table(results)
    lines += [f"- {note}" for note in results.get("notes", [])]
    return "\n".join(lines).rstrip() + "\n"
