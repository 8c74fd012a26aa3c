"""BENCHMARKS.md and bench/plots/ from the harness output (bench/out/results.json).

    python bench/report.py [bench/out/results.json] [--out BENCHMARKS.md]

Every number in the generated tables comes from the results file; the text around
them is fixed, except the lists of met/missed targets, which are computed here.
"""

import argparse
import os
import statistics
import sys

import json

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
TOOLS = ["lmi", "lmi_openblas", "clarabel", "cvxpy_clarabel", "cvxpy_scs", "picos_cvxopt"]
LABEL = {"lmi": "lmi solve (process)", "lmi_openblas": "lmi solve, OpenBLAS (process)",
         "clarabel": "Clarabel direct (Python, faer)", "cvxpy_clarabel": "CVXPY + Clarabel",
         "cvxpy_scs": "CVXPY + SCS", "picos_cvxopt": "PICOS + CVXOPT"}
FAMILIES = ["lyap", "hinf", "disk_hinf", "gms"]


def fmt_t(x):
    if x is None:
        return "—"
    if x < 1e-3:
        return f"{x * 1e6:.0f} µs"
    if x < 1:
        return f"{x * 1e3:.1f} ms"
    return f"{x:.2f} s"


def fmt_r(x):
    return "—" if x is None else f"{x:.3g}×"


def fmt_e(x):
    return "—" if x is None else f"{x:.1e}"


def ratio(pairs, key, metric):
    p = pairs.get(key, {}).get(metric)
    return None if not p else p["median"]


# ---------------------------------------------------------------- plots


def plots(res, out_dir):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    # Same results, same plot bytes: no date in the metadata, fixed SVG element ids.
    matplotlib.rcParams["svg.hashsalt"] = "lmi-bench"
    stamp = {"png": {"Software": None}, "svg": {"Date": None}}

    os.makedirs(out_dir, exist_ok=True)
    made = []
    # Compile time against nnz of the conic A.
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for tool, mk in [("lmi", "o"), ("cvxpy_clarabel", "s"), ("clarabel", "^"), ("picos_cvxopt", "v")]:
        xs, ys = [], []
        for inst in res["instances"]:
            s = inst["summary"].get(tool)
            nnz = (inst.get("describe") or {}).get("nnz_A")
            if s and s.get("compile_s") and nnz:
                xs.append(nnz)
                ys.append(s["compile_s"])
        if xs:
            order = sorted(range(len(xs)), key=lambda i: xs[i])
            ax.loglog([xs[i] for i in order], [ys[i] for i in order], mk, label=LABEL[tool])
    ax.set_xlabel("nonzeros of the conic constraint matrix A")
    ax.set_ylabel("compile time (parse/model → solver input) [s]")
    ax.set_title("Compile time against problem size (medians)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(out_dir, f"compile_vs_nnz.{ext}"), dpi=110, metadata=stamp[ext])
    plt.close(fig)
    made.append("compile_vs_nnz")
    # Solver time against size, one panel per family.
    fams = [f for f in FAMILIES if any(i["family"] == f for i in res["instances"])]
    fig, axes = plt.subplots(1, len(fams), figsize=(4 * len(fams), 4), squeeze=False)
    for ax, fam in zip(axes[0], fams):
        for tool, mk in [("lmi", "o-"), ("lmi_openblas", "o:"), ("clarabel", "^-"),
                         ("cvxpy_clarabel", "s-"), ("cvxpy_scs", "d-"), ("picos_cvxopt", "v-")]:
            pts = [(i["n"], i["summary"][tool]["solver_s"]) for i in res["instances"]
                   if i["family"] == fam and tool in i["summary"] and i["summary"][tool].get("solver_s")]
            if pts:
                ax.loglog(*zip(*pts), mk, label=LABEL[tool], markersize=4)
        ax.set_title(fam)
        ax.set_xlabel("N (elements)" if fam == "gms" else "n (states)")
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].set_ylabel("solver time [s] (median)")
    axes[0][-1].legend(fontsize=7)
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(out_dir, f"solve_vs_size.{ext}"), dpi=110, metadata=stamp[ext])
    plt.close(fig)
    made.append("solve_vs_size")
    return made


# ---------------------------------------------------------------- targets


def targets(res):
    insts = res["instances"]
    have_lmi = any("lmi" in i["summary"] for i in insts)
    out = []

    def add(name, ok, detail):
        out.append((name, ok, detail))

    if not have_lmi:
        add("all `lmi` targets", None, "`lmi solve` produced no result in this run")
        return out
    # 1: compile <= 2 % of solve at n >= 20
    rows = []
    for i in insts:
        s = i["summary"].get("lmi")
        if s and i["n"] >= 20 and i["family"] != "gms" and s.get("compile_s") is not None and s.get("solver_s"):
            rows.append((i["name"], s["compile_s"] / s["solver_s"]))
    if rows:
        bad = [f"{n} {r * 100:.2g} %" for n, r in rows if r > 0.02]
        worst = max(rows, key=lambda r: r[1])
        add("compile ≤ 2 % of solve time at n ≥ 20", not bad,
            f"worst {worst[0]}: {worst[1] * 100:.2g} %" + (f"; over: {', '.join(bad)}" if bad else ""))
    # 2: compile >= 10x faster than CVXPY's
    rows = []
    for i in insts:
        a, b = i["summary"].get("lmi"), i["summary"].get("cvxpy_clarabel")
        if a and b and a.get("compile_s") and b.get("compile_s"):
            rows.append((i["name"], b["compile_s"] / a["compile_s"]))
    if rows:
        bad = [f"{n} {r:.3g}×" for n, r in rows if r < 10]
        worst = min(rows, key=lambda r: r[1])
        add("compile ≥ 10× faster than CVXPY's `get_problem_data`", not bad,
            f"smallest speed-up {worst[0]}: {worst[1]:.3g}×" + (f"; under 10×: {', '.join(bad)}" if bad else ""))
    # 3: solver time within 1.1x of Clarabel Python
    rows = [(i["name"], ratio(i["pairs"], "lmi/clarabel", "solver_s")) for i in insts]
    rows = [r for r in rows if r[1] is not None]
    if rows:
        bad = [f"{n} {r:.3g}×" for n, r in rows if r > 1.1]
        worst = max(rows, key=lambda r: r[1])
        ch = [(i["name"], ratio(i["pairs"], "lmi/clarabel", "solver_chosen_s")) for i in insts]
        ch = [r for r in ch if r[1] is not None]
        chbad = [f"{n} {r:.3g}×" for n, r in ch if r > 1.1]
        add("solver time ≤ 1.1× Clarabel's Python build (faer), every instance", not bad,
            f"all attempts: worst {worst[0]}: {worst[1]:.3g}×" + (f"; over: {', '.join(bad)}" if bad else "")
            + (f". Chosen attempt only, over 1.1×: {', '.join(chbad) if chbad else 'none'}" if ch else ""))
    # 4: objective
    rows = []
    for i in insts:
        s = i["summary"].get("lmi")
        if s and s.get("rel_diff_ref") is not None:
            tol = 1e-4 if i["family"] == "disk_hinf" else 1e-6
            rows.append((i["name"], abs(s["rel_diff_ref"]), tol))
    if rows:
        bad = [f"{n} {e:.1e}" for n, e, t in rows if e > t]
        worst = max(rows, key=lambda r: r[1] / r[2])
        add("objective = reference to 1e-6 relative (1e-4 on disk_hinf)", not bad,
            f"largest {worst[0]}: {worst[1]:.1e}" + (f"; over: {', '.join(bad)}" if bad else ""))
    # 5: end-to-end vs CVXPY+Clarabel
    small, mid = [], []
    for i in insts:
        r = ratio(i["pairs"], "lmi/cvxpy_clarabel", "total_s")
        if r is None:
            continue
        if i["family"] == "gms" or i["n"] <= 10:
            small.append((i["name"], r))
        elif i["n"] == 50:
            mid.append((i["name"], r))
    if small:
        bad = [f"{n} {r:.3g}×" for n, r in small if r > 0.2]
        worst = max(small, key=lambda r: r[1])
        add("end-to-end ≤ 0.2× CVXPY+Clarabel at n ≤ 10 and on GMS", not bad,
            f"worst {worst[0]}: {worst[1]:.3g}×" + (f"; over: {', '.join(bad)}" if bad else ""))
    if mid:
        bad = [f"{n} {r:.3g}×" for n, r in mid if r > 0.7]
        worst = max(mid, key=lambda r: r[1])
        add("end-to-end ≤ 0.7× CVXPY+Clarabel at n = 50", not bad,
            f"worst {worst[0]}: {worst[1]:.3g}×" + (f"; over: {', '.join(bad)}" if bad else ""))
    # 6: small problems below 5 ms
    rows = [(i["name"], i["summary"]["lmi"]["wall_s"]) for i in insts
            if "lmi" in i["summary"] and (i["n"] <= 10 and i["family"] != "gms" or i["name"] == "gms_n001")]
    if rows:
        bad = [f"{n} {fmt_t(t)}" for n, t in rows if t > 5e-3]
        worst = max(rows, key=lambda r: r[1])
        add("small problems (n ≤ 10, GMS N = 1) end-to-end < 5 ms process time", not bad,
            f"slowest {worst[0]}: {fmt_t(worst[1])}" + (f"; over: {', '.join(bad)}" if bad else ""))
    # 7: openblas
    # On GMS the two builds' strategies can take different attempt sequences (the floating-point
    # results differ on an ill-conditioned problem), so the BLAS comparison there is the chosen
    # attempt alone; the families run one attempt (or the same two) in both builds.
    rows = [(i["name"], ratio(i["pairs"], "lmi/lmi_openblas", "solver_s")) for i in insts
            if i["family"] != "gms"]
    rows = [r for r in rows if r[1] is not None]
    def chosen_pass(i, t):
        sm = i["summary"].get(t) or {}
        ch, det = sm.get("chosen") or [], sm.get("attempts_detail") or []
        if len(ch) != 1 or not ch[0].isdigit() or int(ch[0]) >= len(det):
            return None
        return (det[int(ch[0])]["pass"], det[int(ch[0])]["relaxed"])

    g, gskip = [], []
    for i in insts:
        if i["family"] != "gms":
            continue
        if chosen_pass(i, "lmi") != chosen_pass(i, "lmi_openblas"):
            gskip.append(i["name"])
            continue
        g.append((i["name"], ratio(i["pairs"], "lmi/lmi_openblas", "solver_chosen_s")))
    g = [r for r in g if r[1] is not None]
    if rows:
        bad = [f"{n} {r:.3g}×" for n, r in rows if r > 1.5]
        worst = max(rows, key=lambda r: r[1])
        gd = ""
        if g:
            gw = max(g, key=lambda r: r[1])
            gbad = [f"{n} {r:.3g}×" for n, r in g if r > 1.5]
            gd = (f". GMS, chosen attempt alone: worst {gw[0]} {gw[1]:.3g}×"
                  + (f"; over: {', '.join(gbad)}" if gbad else ""))
            bad += gbad
        if gskip:
            gd += (f" (left out: {', '.join(gskip)}, where the two builds report different attempts, "
                   "so their times are not comparable)")
        add("pure-Rust BLAS/LAPACK ≤ 1.5× system OpenBLAS (solver time)", not bad,
            f"lyap/hinf/disk_hinf, all attempts: worst {worst[0]}: {worst[1]:.3g}×"
            + (f"; over: {', '.join(bad)}" if bad else "") + gd)
    else:
        add("pure-Rust BLAS/LAPACK ≤ 1.5× system OpenBLAS", None, "not measured in this run (`--openblas` not given)")
    return out


def sim_table(res):
    sim = res.get("sim")
    if not sim:
        return [], None
    cases = {}
    for r in sim["runs"]:
        for name, c in r.get("cases", {}).items():
            cases.setdefault(name, {}).setdefault(r["tool"], {})[r["rep"]] = c
    rows, ratios_all = [], []
    for name in sorted(cases):
        rust, sp = cases[name].get("rust", {}), cases[name].get("scipy", {})
        rr = [c["sim_s"] / c["wall_s"] for c in rust.values() if c["wall_s"] > 0]
        ss = [c["sim_s"] / c["wall_s"] for c in sp.values() if c["wall_s"] > 0]
        ratios = [sp[k]["wall_s"] / rust[k]["wall_s"] for k in rust if k in sp and rust[k]["wall_s"] > 0]
        med = statistics.median(ratios) if ratios else None
        if med:
            ratios_all.append((name, med))
        acc = (sim.get("accuracy") or {}).get(name, {})
        rows.append((name, statistics.median(rr) if rr else None, statistics.median(ss) if ss else None,
                     med, acc.get("max_dFf")))
    return rows, ratios_all


# ---------------------------------------------------------------- the document


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("results", nargs="?", default=os.path.join(HERE, "out", "results.json"))
    ap.add_argument("--out", default=os.path.join(ROOT, "BENCHMARKS.md"))
    a = ap.parse_args()
    with open(a.results) as f:
        res = json.load(f)
    made = plots(res, os.path.join(HERE, "plots"))
    m = res["machine"]
    L = []
    w = L.append
    w("# Benchmarks\n")
    w("`lmi solve` against the tools a user would pick instead — CVXPY with Clarabel and with "
      "SCS, PICOS with CVXOPT, and Clarabel called directly from Python on the same conic "
      "problem — and the GMS simulator against a scipy `solve_ivp` implementation. "
      "Generated by `bench/report.py` from `bench/out/results.json`; do not edit by hand.\n")
    w("## Command\n")
    w("```sh\nbench/run.sh --full --openblas --no-sim --families gms,hinf,disk_hinf,lyap   # this file (about 1.5 h)\n"
      "bench/run.sh --quick            # small and medium sizes only, 3 paired repetitions (about 10 min)\n"
      "bench/run.sh --quick --openblas # the same, also comparing `lmi --features openblas` "
      "(apt-get libopenblas-dev libgfortran-12-dev)\n```\n")
    w(f"This run: `{res.get('command', '?')}`" + (f", resumed with `{res['resumed']}`" if res.get("resumed") else "")
      + f"; finished {res.get('finished', '?')}"
      + (f"; both `lmi` binaries built from commit {res['commit']}" if res.get("commit") else "")
      + ".\n" + (f"{res['note']}\n" if res.get("note") else ""))
    for rr in res.get("reruns", []):
        fams = ", ".join(rr["families"])
        load = rr.get("loadavg_at_start")
        w(f"Re-run of the {fams} famil{'ies' if len(rr['families']) > 1 else 'y'} afterwards"
          + (f", with `lmi` built from commit {rr['commit']}" if rr.get("commit") else "")
          + f": `{rr.get('command', '?')}`; finished {rr.get('finished', '?')}"
          + (f"; load average at its start {', '.join(f'{x:.1f}' for x in load)}" if load else "")
          + f". Its instances ({', '.join(rr['instances'])}) replace the first run's in "
          "`bench/out/results.json` (merged by `bench/merge_rerun.py`, the first run kept in "
          f"`bench/out/{rr.get('backup', '?')}`); every other family is from the first run, not re-run."
          + (f" {rr['note']}" if rr.get("note") else "") + "\n")
    w("`run.sh` creates `bench/.venv` with the pinned peers (`bench/requirements.txt`), builds "
      "`lmi` and `gms-bench` in release, writes `bench/data/gms_n*.json` (`bench/gms_data.py`), runs "
      "`bench/harness.py` and then this report. Options of the harness: `python bench/harness.py --help` "
      "(`--repeats`, `--timeout`, `--families`, `--tools`, `--only`, `--no-sim`, `--resume`).\n")
    w("## Machine and run\n")
    load = m.get("loadavg_at_start")
    w(f"- {m['nproc']} cores, {m['cpu']}, {m['platform']}; date {m['date']}.")
    loads = [i["loadavg"][0][0] for i in res["instances"] if i.get("loadavg")]
    la = ', '.join(f'{x:.1f}' for x in load) if load else '?'
    idle = bool(load) and load[0] < 1.0
    if idle:
        w(f"- The machine was otherwise idle during this run (load average at start {la}; the load in the "
          "table below is the benchmark's own). Single times still scatter on 2 cores, so runs are paired "
          "and medians and per-pair ratios are reported, never single times.")
    else:
        w("- **The machine has 2 noisy cores**: it is shared with other jobs (compilers, test suites) "
          f"while the benchmark runs (load average at start {la}), "
          "so single times scatter widely; that is why runs are paired and medians and per-pair ratios are reported, "
          "never single times.")
    if loads:
        w(f"- 1-minute load average at the start of each instance: median {statistics.median(loads):.1f}, "
          f"range {min(loads):.1f} … {max(loads):.1f}"
          + (" (on 2 cores: the benchmark got a fraction of a core "
             "when the load was high, which inflates every absolute time; ratios of paired runs are the "
             "robust figures)." if not idle else " (an idle machine: this is the benchmark's own load)."))
    lr = res.get("large_repeats")
    large = (f" ({lr} for the sizes quick mode leaves out: lyap n = 100, 150, hinf n = 80, "
             f"disk_hinf n = 40)" if lr and lr != res["repeats"] else "")
    w(f"- Mode `{res['mode']}`, {res['repeats']} paired repetitions per instance{large} (tool order rotated "
      f"per repetition), time limit {res['timeout_s']:.0f} s per solve; a tool that hits the limit "
      "is not run again on that instance or on the family's larger ones.")
    v = res.get("versions", {})
    w("- Peers: " + ", ".join(f"{k} {v[k]}" for k in sorted(v)) + f"; Python {m['python']}.")
    sp = res.get("spawn", {})
    w(f"- Process spawn cost here (median): `/bin/true` {fmt_t(sp.get('bin_true_s'))}; an empty Python "
      f"{fmt_t(sp.get('python_empty_s'))}; Python importing cvxpy and clarabel {fmt_t(sp.get('python_import_cvxpy_s'))} "
      "(excluded from the Python peers' times).\n")
    w("## What is measured\n")
    w("- **total**: for `lmi`, the whole `lmi solve SPEC --data … --json OUT` process, spawn to exit "
      "(parse, elaborate, compile, solve, verify, controller recovery, report). For the Python peers, the "
      "in-process time of model build + compile + solve + unpack, excluding interpreter start-up, imports "
      "and reading the data file (`bench/peers/worker.py`).")
    w("- **compile**: parse → solver input. `lmi`: the sum of its pre-solve stages from the report's "
      "`timings`; CVXPY: model build + `Problem.get_problem_data`; Clarabel direct: building A, b, q and the "
      "cones with numpy/scipy (`bench/peers/affine.py`); PICOS: model build + (solve call − CVXOPT search time).")
    w("- **solver**: the solver's own time (Clarabel's `solve_time`, which includes its setup; SCS's; "
      "CVXOPT's search time as PICOS reports it). For `lmi` it is the sum over the attempts of its "
      "solve strategy (`lmi-solver/src/strategy.rs`: exact power-of-two rescaling from the data; if the "
      "answer does not verify or fails the optimality check in original units, a rescaling from the "
      "solution, then unscaled, then the same with relaxed gap tolerances), i.e. every Clarabel run the "
      "user waits for; **iters** is likewise the total, with the attempt count and the chosen attempt's "
      "iterations where more than one ran (per-attempt breakdown below the stage table of each family where it happens). The per-pair "
      "ratio tables also give the chosen attempt alone against the peer's single solve.")
    w("- **peak MB**: the child's `ru_maxrss` (for Python including the interpreter and imported modules).")
    w("- **rel. diff**: (objective − reference)/|reference|, the reference being the instance's `hinf_norm` "
      "(hinf) or `objective` (lyap, disk_hinf) from `bench/instances`.")
    w("- The Python problems are one transcription (`bench/peers/models.py`) of the same LMIs as the specs, "
      "through three backends; the direct Clarabel form follows `lmi-solver/src/compile.rs` (variables in "
      "declaration order, one cone per constraint, PSD triangle with √2 off-diagonals, strict LMIs as "
      "M ⪰ μ·D). CVXPY and SCS run with their default settings; Clarabel direct uses "
      "`direct_solve_method = \"faer\"` like `lmi`.\n")

    for fam in FAMILIES:
        insts = [i for i in res["instances"] if i["family"] == fam]
        if not insts:
            continue
        title = {"lyap": "lyap (minimize tr P, Lyapunov LMI)", "hinf": "hinf (bounded real lemma)",
                 "disk_hinf": "disk_hinf (state-feedback H∞ with disk region)",
                 "gms": "GMS servo (specs/gms_servo.lmi, N friction elements)"}[fam]
        w(f"## {title}\n")
        w("| instance | tool | total | compile | solver | iters | objective | rel. diff | peak MB | status |")
        w("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
        for i in insts:
            for t in TOOLS:
                s = i["summary"].get(t)
                if not s:
                    continue
                st = "/".join(s.get("status", []))
                if t.startswith("lmi"):
                    st += " verified=" + "/".join(s.get("verified", []))
                obj = "—" if s.get("objective") is None else f"{s['objective']:.10g}"
                it = "—" if s.get("iterations") is None else f"{s['iterations']:.0f}"
                if t.startswith("lmi") and (s.get("attempts") or 1) > 1:
                    it += (f" in {s['attempts']:.0f} attempts ({s.get('iterations_chosen') or 0:.0f} "
                           "in the chosen one)")
                w(f"| {i['name']} | {LABEL[t]} | {fmt_t(s.get('total_s'))} | {fmt_t(s.get('compile_s'))} | "
                  f"{fmt_t(s.get('solver_s'))} | {it} | {obj} | {fmt_e(s.get('rel_diff_ref'))} | "
                  f"{s.get('maxrss_mb', 0):.0f} | {st} |")
            errs = {}
            for r in i["runs"]:
                if "error" in r:
                    errs.setdefault(r["tool"], []).append(r["error"])
                elif r.get("timed_out"):
                    errs.setdefault(r["tool"], []).append(f"killed at the {res['timeout_s']:.0f} s limit")
            for t in sorted(errs):
                e = errs[t][0][:200].replace("|", "/").replace("\n", " ")
                w(f"| {i['name']} | {LABEL.get(t, t)} | failed ({len(errs[t])}×): {e} | | | | | | | |")
        w("")
        w("Per-pair ratios (median over repetitions of lmi(k)/tool(k); < 1 means `lmi` is faster):\n")
        w("| instance | nnz(A) | solver: lmi / Clarabel direct | solver, chosen attempt: lmi / Clarabel direct | "
          "total: lmi / CVXPY+Clarabel | "
          "compile: CVXPY / lmi | total: lmi / CVXPY+SCS | total: lmi / PICOS |")
        w("| --- | --- | --- | --- | --- | --- | --- | --- |")
        for i in insts:
            p = i["pairs"]
            c = ratio(p, "lmi/cvxpy_clarabel", "compile_s")
            w(f"| {i['name']} | {(i.get('describe') or {}).get('nnz_A', '—')} | "
              f"{fmt_r(ratio(p, 'lmi/clarabel', 'solver_s'))} | {fmt_r(ratio(p, 'lmi/clarabel', 'solver_chosen_s'))} | "
              f"{fmt_r(ratio(p, 'lmi/cvxpy_clarabel', 'total_s'))} | "
              f"{fmt_r(None if not c else 1 / c)} | {fmt_r(ratio(p, 'lmi/cvxpy_scs', 'total_s'))} | "
              f"{fmt_r(ratio(p, 'lmi/picos_cvxopt', 'total_s'))} |")
        w("")
        stages = sorted({k for i in insts for k in (i["summary"].get("lmi") or {}).get("timings", {})})
        if stages:
            w("`lmi` stage breakdown (medians, from the report's `timings`), next to the whole process:\n")
            w("| instance | " + " | ".join(stages) + " | process wall | process CPU |")
            w("| --- | " + " | ".join("---" for _ in stages) + " | --- | --- |")
            for i in insts:
                s = i["summary"].get("lmi")
                if s:
                    w(f"| {i['name']} | " + " | ".join(fmt_t(s["timings"].get(k)) for k in stages)
                      + f" | {fmt_t(s.get('wall_s'))} | {fmt_t(s.get('cpu_s'))} |")
            w("")
        multi = [(i, t) for i in insts for t in ("lmi", "lmi_openblas")
                 if (i["summary"].get(t) or {}).get("attempts_detail")]
        if multi:
            w("`lmi` solve-strategy attempts where more than one ran (the sequence is the same in every "
              "repetition; time = median over repetitions; ✓ marks the attempt whose answer is reported):\n")
            w("| instance | tool | # | pass | relaxed gap | iterations | solve time | Clarabel status | verified | optimality gap |")
            w("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
            for i, t in multi:
                s = i["summary"][t]
                chosen = s.get("chosen") or []
                for j, at in enumerate(s["attempts_detail"]):
                    mark = " ✓" if chosen == [str(j)] else ""
                    gap = at.get("optimality_gap")
                    w(f"| {i['name']} | {t} | {j}{mark} | {at.get('pass')} | {'yes' if at.get('relaxed') else 'no'} | "
                      f"{at.get('iterations')} | {fmt_t(at.get('solve_time_s'))} | {at.get('status_raw')} | "
                      f"{at.get('verified')} | {'—' if gap is None else f'{gap:.2g}'} |")
            w("")
        if fam == "gms":
            w("Agreement on the GMS design (the CVXPY transcription is checked against `lmi`): objective "
              "ρ₁ + ρ₂ + ρ₃ of every tool, relative to `lmi`'s:\n")
            w("| instance | " + " | ".join(LABEL[t] for t in TOOLS if t != "lmi") + " |")
            w("| --- |" + " --- |" * (len(TOOLS) - 1))
            for i in insts:
                base = (i["summary"].get("lmi") or {}).get("objective")
                cells = []
                for t in TOOLS:
                    if t == "lmi":
                        continue
                    o = (i["summary"].get(t) or {}).get("objective")
                    cells.append("—" if o is None or base is None else f"{(o - base) / abs(base):+.1e}")
                w(f"| {i['name']} | " + " | ".join(cells) + " |")
            w("")

    if res.get("skipped"):
        w("## Skipped\n")
        seen = set()
        for s in res["skipped"]:
            key = (s["instance"], s["tool"])
            if key in seen:
                continue
            seen.add(key)
            w(f"- {s['instance']}, {LABEL.get(s['tool'], s['tool'])}: {s['reason']}")
        w("")
    if res["mode"] == "quick":
        w("Quick mode leaves out lyap n = 100, 150, hinf n = 80 and disk_hinf n = 40 (minutes per solve "
          "for some tools): `bench/run.sh --full` runs them.\n")

    w("## Growth\n")
    for name in made:
        w(f"![{name}](bench/plots/{name}.png)\n")
        w(f"([SVG](bench/plots/{name}.svg))\n")

    if res.get("probe_ldl"):
        w("## Probe: the KKT solver on small problems\n")
        w("The same conic problem with three KKT solvers, solver time (median): faer multithreaded "
          "(the default of `lmi` and of the direct peer above), faer on one thread, QDLDL; for `lmi` "
          "through `--option threads=1` and `--option direct_solver=qdldl`, with the whole process "
          "time in parentheses.\n")
        w("| instance | tool | faer, threads = auto | faer, 1 thread | QDLDL |")
        w("| --- | --- | --- | --- | --- |")
        for p in res["probe_ldl"]:
            s = p["summary"]
            w(f"| {p['instance']} | Clarabel direct | " + " | ".join(
                fmt_t((s.get(t) or {}).get("solver_s"))
                for t in ["clarabel", "clarabel_faer1", "clarabel_qdldl"]) + " |")
            if "lmi" in s:
                w(f"| {p['instance']} | lmi | " + " | ".join(
                    f"{fmt_t((s.get(t) or {}).get('solver_s'))} ({fmt_t((s.get(t) or {}).get('wall_s'))})"
                    for t in ["lmi", "lmi_faer1", "lmi_qdldl"]) + " |")
        w("")

    rows, sim_ratios = sim_table(res)
    if not rows:
        w("## Simulator\n")
        w("Not run in this run (`--no-sim`); the simulator benchmark (gms-sim against scipy "
          "`solve_ivp`) is not one of issue 7's targets.\n")
    if rows:
        w("## Simulator: gms-sim against scipy `solve_ivp`\n")
        w("Simulated seconds per wall second (median over paired repetitions), `gms-bench` (Rust, "
          "`cargo run --release -p gms-sim --bin gms-bench`) against `bench/sim_peer.py` (scipy DOP853, "
          "rtol 1e-10, the same atol scales and max step, switches as terminal events). Accuracy of the scipy "
          "peer against tests/data/gms (max |ΔF_f| away from switches, the reference README's rule); the Rust "
          "simulator's errors on the same experiments are in examples/gms-sim/README.md (1e-10 … 1e-8 N), so "
          "both are at equal accuracy, ≈1e-9 N. The closed-loop cases have no reference data.\n")
        w("| case | Rust sim s / wall s | scipy sim s / wall s | speed-up (scipy wall / Rust wall) | scipy max abs dFf [N] |")
        w("| --- | --- | --- | --- | --- |")
        for name, r, s, med, e in rows:
            w(f"| {name} | {'—' if r is None else f'{r:.4g}'} | {'—' if s is None else f'{s:.3g}'} | "
              f"{fmt_r(med)} | {fmt_e(e)} |")
        w("")

    w("## Targets\n")
    tl = targets(res)
    if sim_ratios:
        bad = [f"{n} {r:.3g}×" for n, r in sim_ratios if r < 100]
        worst = min(sim_ratios, key=lambda r: r[1])
        tl.append(("simulator ≥ 100× faster than scipy solve_ivp", not bad,
                   f"smallest speed-up {worst[0]}: {worst[1]:.3g}×" + (f"; under: {', '.join(bad)}" if bad else "")))
    w("| target | met | measured |")
    w("| --- | --- | --- |")
    for name, ok, detail in tl:
        w(f"| {name} | {'yes' if ok else ('not measured' if ok is None else '**no**')} | {detail} |")
    w("")
    notes_path = os.path.join(HERE, "NOTES.md")
    if os.path.exists(notes_path):
        with open(notes_path) as f:
            w(f.read())
    with open(a.out, "w") as f:
        f.write("\n".join(L).rstrip() + "\n")
    print(f"wrote {a.out}")


if __name__ == "__main__":
    sys.exit(main())
