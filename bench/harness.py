"""The benchmark harness: `lmi solve` against the tools a user would pick instead, and
the GMS simulator against a scipy implementation, on the same instances in one run.

Run through bench/run.sh (which makes the virtualenv and builds the binaries); the
options are those of `python bench/harness.py --help`.  Output: bench/out/results.json
(every single run, the machine, the summary), then bench/report.py turns it into
BENCHMARKS.md and the plots.

Method:
- every solve is a fresh process: `lmi` is timed as the whole process (spawn to reap),
  a Python peer (a child forked from a warm interpreter, peers/worker.py --serve) by its
  own in-process timers, which exclude the interpreter start-up and imports;
- peak memory is the child's `ru_maxrss` (os.wait4), for Python including the
  interpreter and the imported modules;
- runs are paired: within an instance, repetition k runs every tool once, in an order
  rotated by k (A B C, B C A, ...), so that slow drifts of a noisy machine hit every
  tool alike; a ratio is taken per repetition (same k) and the median of those ratios
  is reported next to the medians of the times;
- a solve that exceeds the time limit is killed; the tool is then skipped for the
  remaining repetitions of that instance and for the larger instances of the family,
  and the skip is recorded with its reason.
"""

import argparse
import datetime
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

PEERS = ["clarabel", "cvxpy_clarabel", "cvxpy_scs", "picos_cvxopt"]

FAMILY_SIZES = {
    "lyap": [5, 10, 20, 50, 100, 150],
    "hinf": [5, 10, 20, 40, 80],
    "disk_hinf": [4, 10, 20, 40],
    "gms": [1, 2, 5, 10, 20, 50],
}
QUICK_MAX = {"lyap": 50, "hinf": 40, "disk_hinf": 20, "gms": 50}
# Quick mode: (family, tool) -> (largest size run, why).  Full mode runs them all.
QUICK_TOOL_MAX = {
    ("gms", "cvxpy_scs"): (2, "SCS runs ~50 s per GMS solve (into its iteration limit, off the "
                              "optimum) at N = 1, 2; quick mode leaves N > 2 out"),
    ("gms", "picos_cvxopt"): (2, "CVXOPT fails on the GMS problem at N = 1, 2 (division by zero "
                                 "in its scaling update after ~16 s); quick mode leaves N > 2 out"),
}


# --------------------------------------------------------------------- instances


# Full mode: (family, tool) -> (largest size run, why).
FULL_TOOL_MAX = {
    (fam, "lmi_openblas"): (QUICK_MAX[fam], "the BLAS provider comparison (lmi with OpenBLAS) is run "
                                            "on the quick sizes only, to keep the full run within ~1.5 h")
    for fam in QUICK_MAX
}


def instances(mode, families):
    out = []
    for fam in families:
        for n in FAMILY_SIZES[fam]:
            if mode == "quick" and n > QUICK_MAX[fam]:
                continue
            if fam == "gms":
                path = os.path.join(HERE, "data", f"gms_n{n:03d}.json")
                out.append({
                    "name": f"gms_n{n:03d}", "family": fam, "n": n,
                    "spec": os.path.join(ROOT, "specs", "gms_servo.lmi"),
                    "data_file": path, "pointer": "", "reference": None,
                })
                continue
            path = os.path.join(HERE, "instances", f"{fam}_n{n:03d}.json")
            with open(path) as f:
                inst = json.load(f)
            ref = inst["reference"]
            out.append({
                "name": inst["name"], "family": fam, "n": n,
                "spec": os.path.join(HERE, "specs", f"{fam}.lmi"),
                "data_file": path, "pointer": "/data",
                "reference": ref.get("hinf_norm", ref.get("objective")),
                "reference_kind": "hinf_norm" if "hinf_norm" in ref else "objective",
            })
    return out


# --------------------------------------------------------------------- processes


def run_process(cmd, timeout, cwd=None, env=None):
    """Runs cmd; returns wall time (spawn to reap), rusage, exit code, stdout, stderr."""
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        t0 = time.perf_counter()
        p = subprocess.Popen(cmd, stdout=out, stderr=err, cwd=cwd, env=env)
        res = {}

        def waiter():
            _, status, ru = os.wait4(p.pid, 0)
            res["t1"] = time.perf_counter()
            res["status"] = status
            res["ru"] = ru

        th = threading.Thread(target=waiter)
        th.start()
        th.join(timeout)
        timed_out = th.is_alive()
        if timed_out:
            p.kill()
            th.join()
        p.returncode = os.waitstatus_to_exitcode(res["status"])
        out.seek(0)
        err.seek(0)
        ru = res["ru"]
        return {
            "wall_s": res["t1"] - t0,
            "cpu_s": ru.ru_utime + ru.ru_stime,
            "maxrss_mb": ru.ru_maxrss / 1024.0,
            "exit": p.returncode,
            "timed_out": timed_out,
            "stdout": out.read().decode(errors="replace"),
            "stderr": err.read().decode(errors="replace"),
        }


def run_lmi(binary, inst, timeout, tool, extra=()):
    with tempfile.TemporaryDirectory() as d:
        report = os.path.join(d, "report.json")
        data = inst["data_file"] + ("#" + inst["pointer"] if inst["pointer"] else "")
        cmd = [binary, "solve", inst["spec"], "--data", data, "--json", report, *extra]
        r = run_process(cmd, timeout, cwd=ROOT)
        rec = {"tool": tool, "wall_s": r["wall_s"], "total_s": r["wall_s"], "cpu_s": r["cpu_s"],
               "maxrss_mb": r["maxrss_mb"], "exit": r["exit"], "timed_out": r["timed_out"]}
        if r["timed_out"]:
            return rec
        try:
            with open(report) as f:
                rep = json.load(f)
        except (OSError, ValueError) as e:
            rec["error"] = (f"no report ({type(e).__name__}); exit {r['exit']}; "
                            f"stderr: {r['stderr'][-400:]}")
            return rec
        solver = rep.get("solver") or {}
        timings = {k: v for k, v in (rep.get("timings") or {}).items() if isinstance(v, (int, float))}
        # The solve strategy (lmi-solver/src/strategy.rs) may run several attempts (data pass,
        # solution pass, unscaled, relaxed gap); `solver` describes the chosen one and
        # `timings.solve_s` sums them.  solver_s and iterations are what ran in total, the
        # *_chosen figures the one attempt whose answer is reported.
        attempts = [a for a in ((rep.get("strategy") or {}).get("attempts") or [])
                    if isinstance(a, dict)]
        a_time = [a.get("solve_time_s") for a in attempts]
        a_iter = [a.get("iterations") for a in attempts]
        total_time = (sum(a_time) if attempts and all(isinstance(x, (int, float)) for x in a_time)
                      else solver.get("solve_time_s"))
        total_iter = (sum(a_iter) if attempts and all(isinstance(x, int) for x in a_iter)
                      else solver.get("iterations"))
        rec.update({
            "status": rep.get("status"),
            "verified": rep.get("verified"),
            "objective": rep.get("objective"),
            "iterations": total_iter,
            "iterations_chosen": solver.get("iterations"),
            "solver_s": total_time,
            "solver_chosen_s": solver.get("solve_time_s"),
            "attempts": len(attempts) if attempts else 1,
            "chosen": (rep.get("strategy") or {}).get("chosen"),
            "status_raw": solver.get("status_raw"),
            "timings": timings,
        })
        if len(attempts) > 1:
            rec["attempts_detail"] = [
                {k: a.get(k) for k in ("pass", "relaxed", "iterations", "solve_time_s",
                                       "status_raw", "verified", "optimality_gap")}
                for a in attempts]
        # parse -> solver input: every stage before the solve that the report times.
        pre = [v for k, v in timings.items()
               if k.startswith(("front", "parse", "elaborate", "compile", "load", "read"))]
        rec["compile_s"] = sum(pre) if pre else None
        return rec


class PeerServer:
    """The warm fork server of peers/worker.py (one per harness run)."""

    def __init__(self, python):
        self.python = python
        self.proc = None

    def request(self, req):
        if self.proc is None or self.proc.poll() is not None:
            self.proc = subprocess.Popen([self.python, "-m", "peers.worker", "--serve"], cwd=HERE,
                                         stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        self.proc.stdin.write(json.dumps(req) + "\n")
        self.proc.stdin.flush()
        line = self.proc.stdout.readline()
        return json.loads(line) if line else None

    def close(self):
        if self.proc is not None and self.proc.poll() is None:
            self.proc.stdin.close()
            self.proc.wait()


SERVER = None


def run_peer(python, tool, inst, timeout):
    global SERVER
    if SERVER is None:
        SERVER = PeerServer(python)
    resp = SERVER.request({"tool": tool, "family": inst["family"], "path": inst["data_file"],
                           "pointer": inst["pointer"], "timeout": timeout})
    if resp is None:
        return {"tool": tool, "error": "the peer server died", "timed_out": False}
    rec = {"tool": tool, "wall_s": resp["wall_s"], "cpu_s": resp["cpu_s"],
           "maxrss_mb": resp["maxrss_mb"], "timed_out": resp["timed_out"]}
    if resp["timed_out"]:
        return rec
    if resp.get("result") is None:
        rec["error"] = f"the child ended without a result (wait status {resp.get('status')})"
        return rec
    rec.update(resp["result"])
    return rec


# --------------------------------------------------------------------- summary


def med(xs):
    xs = [x for x in xs if isinstance(x, (int, float))]
    return statistics.median(xs) if xs else None


def summarize(inst, runs, tools):
    s = {}
    for t in tools:
        rs = [r for r in runs if r["tool"] == t and not r.get("timed_out") and "error" not in r]
        if not rs:
            continue
        keys = ["total_s", "compile_s", "solver_s", "solve_wall_s", "build_s", "wall_s", "cpu_s",
                "maxrss_mb", "iterations", "objective"]
        s[t] = {k: med([r.get(k) for r in rs]) for k in keys}
        s[t]["reps"] = len(rs)
        s[t]["status"] = sorted({str(r.get("status")) for r in rs})
        if t.startswith("lmi"):
            s[t]["verified"] = sorted({str(r.get("verified")) for r in rs})
            stages = sorted({k for r in rs for k in r.get("timings", {})})
            s[t]["timings"] = {k: med([r.get("timings", {}).get(k) for r in rs]) for k in stages}
            for k in ("attempts", "iterations_chosen", "solver_chosen_s"):
                s[t][k] = med([r.get(k) for r in rs])
            s[t]["chosen"] = sorted({str(r.get("chosen")) for r in rs})
            # Per-attempt breakdown (the pass sequence is deterministic; times are medians
            # over the repetitions that ran the same sequence).
            details = [r["attempts_detail"] for r in rs if r.get("attempts_detail")]
            if details:
                seq = [(a["pass"], a["relaxed"]) for a in details[0]]
                same = [d for d in details if [(a["pass"], a["relaxed"]) for a in d] == seq]
                s[t]["attempts_detail"] = [
                    {**details[0][j],
                     "solve_time_s": med([d[j].get("solve_time_s") for d in same]),
                     "reps": len(same)}
                    for j in range(len(seq))]
        ref = inst.get("reference")
        obj = s[t]["objective"]
        if ref is not None and obj is not None:
            s[t]["rel_diff_ref"] = (obj - ref) / abs(ref)
    return s


def pair_ratios(runs, a, b, key):
    """Median over repetitions k of run(a, k)[key] / run(b, k)[key]."""
    good = [r for r in runs if not r.get("timed_out") and "error" not in r]
    ra = {r["rep"]: r.get(key) for r in good if r["tool"] == a}
    rb = {r["rep"]: r.get(key) for r in good if r["tool"] == b}
    vals = [ra[k] / rb[k] for k in ra if k in rb and isinstance(ra[k], (int, float))
            and isinstance(rb[k], (int, float)) and rb[k] > 0]
    return {"median": statistics.median(vals), "n": len(vals), "min": min(vals),
            "max": max(vals)} if vals else None


# --------------------------------------------------------------------- simulator


def run_sim(gms_bench, python, repeats, timeout):
    """gms-bench (Rust) and sim_peer.py (scipy) alternately, `repeats` pairs."""
    runs = []
    for k in range(repeats):
        order = [("rust", [gms_bench, "--repeat", "1"]),
                 ("scipy", [python, os.path.join(HERE, "sim_peer.py"), "--bench"])]
        if k % 2:
            order.reverse()
        for tool, cmd in order:
            r = run_process(cmd, timeout, cwd=ROOT)
            rec = {"tool": tool, "rep": k, "wall_s": r["wall_s"], "exit": r["exit"],
                   "timed_out": r["timed_out"], "cases": {}}
            if tool == "rust":
                for line in r["stdout"].splitlines()[1:]:
                    f = line.split()
                    if len(f) >= 6:
                        rec["cases"][f[0]] = {"sim_s": float(f[1]), "wall_s": float(f[2]),
                                              "steps": int(f[4]), "rhs": int(f[5])}
            else:
                try:
                    rec["cases"] = json.loads(r["stdout"].strip().splitlines()[-1])
                except (ValueError, IndexError):
                    rec["error"] = r["stderr"][-600:]
            runs.append(rec)
            print(f"  sim {tool} rep {k}: {r['wall_s']:.2f} s", flush=True)
    return runs


def run_sim_accuracy(python, timeout):
    r = run_process([python, os.path.join(HERE, "sim_peer.py"), "--accuracy"], timeout, cwd=ROOT)
    try:
        return json.loads(r["stdout"].strip().splitlines()[-1])
    except (ValueError, IndexError):
        return {"error": r["stderr"][-600:]}


# --------------------------------------------------------------------- main


def machine():
    cpu = "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        load = os.getloadavg()
    except OSError:
        load = None
    return {"nproc": os.cpu_count(), "cpu": cpu, "date": datetime.date.today().isoformat(),
            "platform": platform.platform(), "python": platform.python_version(),
            "loadavg_at_start": load}


def versions(python):
    code = ("import json,cvxpy,clarabel,scs,picos,cvxopt,numpy,scipy,matplotlib;"
            "print(json.dumps({m.__name__: getattr(m,'__version__','?') for m in "
            "[cvxpy,clarabel,scs,picos,cvxopt,numpy,scipy,matplotlib]}))")
    r = subprocess.run([python, "-c", code], capture_output=True, text=True)
    try:
        return json.loads(r.stdout)
    except ValueError:
        return {"error": r.stderr[-300:]}


def spawn_baseline(python, reps=20):
    """What spawning costs here: /bin/true, and an empty Python interpreter."""
    t = [run_process(["/bin/true"], 10)["wall_s"] for _ in range(reps)]
    p = [run_process([python, "-c", "pass"], 10)["wall_s"] for _ in range(5)]
    imp = [run_process([python, "-c", "import cvxpy, clarabel"], 60, cwd=HERE)["wall_s"]
           for _ in range(3)]
    return {"bin_true_s": statistics.median(t), "python_empty_s": statistics.median(p),
            "python_import_cvxpy_s": statistics.median(imp)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--quick", action="store_true", help="small and medium sizes, 3 repeats (default)")
    g.add_argument("--full", action="store_true",
                   help="every size, 3 repeats (--large-repeats for the sizes quick mode leaves out)")
    ap.add_argument("--lmi", help="the release `lmi` binary (without it, the peers only)")
    ap.add_argument("--lmi-openblas", help="a second `lmi` built with --features openblas")
    ap.add_argument("--gms-bench", help="the release `gms-bench` binary (simulator benchmark)")
    ap.add_argument("--python", default=sys.executable, help="the virtualenv's python")
    ap.add_argument("--repeats", type=int)
    ap.add_argument("--large-repeats", type=int,
                    help="full mode: repetitions for the sizes beyond quick mode's (default 2; "
                         "lyap n = 100 alone is ~10 min per repetition over the five tools)")
    ap.add_argument("--timeout", type=float, help="time limit per solve in seconds")
    ap.add_argument("--families", default="lyap,hinf,disk_hinf,gms")
    ap.add_argument("--tools", default=",".join(["lmi"] + PEERS))
    ap.add_argument("--only", help="comma-separated instance names")
    ap.add_argument("--no-sim", action="store_true")
    ap.add_argument("--sim-repeats", type=int, help="paired simulator repetitions (quick 2, full 3)")
    ap.add_argument("--out", default=os.path.join(HERE, "out", "results.json"))
    ap.add_argument("--resume", action="store_true",
                    help="keep the instances already in --out and run only the missing parts")
    a = ap.parse_args()
    a.python = os.path.abspath(a.python) if os.sep in a.python else a.python
    mode = "full" if a.full else "quick"
    repeats = a.repeats or 3
    large_repeats = min(a.large_repeats or 2, repeats)
    timeout = a.timeout or (300.0 if mode == "full" else 90.0)
    tools = a.tools.split(",")
    if not a.lmi:
        tools = [t for t in tools if t != "lmi"]
    if a.lmi_openblas and "lmi_openblas" not in tools:
        tools.append("lmi_openblas")
    insts = instances(mode, a.families.split(","))
    if a.only:
        keep = set(a.only.split(","))
        insts = [i for i in insts if i["name"] in keep]

    results = {"format": "lmi-bench-results/1", "mode": mode, "repeats": repeats,
               "large_repeats": large_repeats if mode == "full" else None,
               "timeout_s": timeout, "tools": tools, "machine": machine(),
               "versions": versions(a.python), "command": " ".join(sys.argv),
               "spawn": spawn_baseline(a.python), "instances": [], "skipped": []}
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    if a.resume and os.path.exists(a.out):
        with open(a.out) as f:
            old = json.load(f)
        done = {i["name"] for i in old["instances"]}
        insts = [i for i in insts if i["name"] not in done]
        results = {**old, "resumed": results["command"]}
    dead = {}  # (family, tool) -> reason: larger instances of the family are skipped
    for inst in insts:
        print(f"{inst['name']}", flush=True)
        load0 = os.getloadavg()
        desc = run_peer(a.python, "describe", inst, 600)
        runs = []
        active = []
        for t in tools:
            lim = (QUICK_TOOL_MAX if mode == "quick" else FULL_TOOL_MAX).get((inst["family"], t))
            if lim and inst["n"] > lim[0]:
                results["skipped"].append({"instance": inst["name"], "tool": t, "reason": lim[1]})
            elif (inst["family"], t) in dead:
                results["skipped"].append({"instance": inst["name"], "tool": t,
                                           "reason": dead[(inst["family"], t)]})
            else:
                active.append(t)
        reps = large_repeats if mode == "full" and inst["n"] > QUICK_MAX[inst["family"]] else repeats
        for k in range(reps):
            order = active[k % len(active):] + active[: k % len(active)] if active else []
            for t in order:
                if (inst["name"], t) in dead:
                    continue
                if t == "lmi":
                    r = run_lmi(a.lmi, inst, timeout, t)
                elif t == "lmi_openblas":
                    r = run_lmi(a.lmi_openblas, inst, timeout, t)
                else:
                    r = run_peer(a.python, t, inst, timeout)
                r["rep"] = k
                runs.append(r)
                shown = r.get("total_s") or r.get("wall_s")
                print(f"  {t:15s} rep {k}: {shown:9.4f} s  obj {r.get('objective')}"
                      f"{'  TIMEOUT' if r.get('timed_out') else ''}"
                      f"{'  ERROR ' + r['error'][:120] if 'error' in r else ''}", flush=True)
                if r.get("timed_out"):
                    reason = f"timed out at {timeout:.0f} s on {inst['name']}"
                    dead[(inst["name"], t)] = reason
                    dead[(inst["family"], t)] = reason
                    results["skipped"].append({"instance": inst["name"], "tool": t,
                                               "reason": reason + f" (repetition {k})"})
        summ = summarize(inst, runs, tools)
        pairs = {}
        for base in [t for t in tools if t.startswith("lmi")]:
            for other in tools:
                if other == base or (base == "lmi_openblas"):
                    continue
                pairs[f"{base}/{other}"] = {
                    "total_s": pair_ratios(runs, base, other, "total_s"),
                    "solver_s": pair_ratios(runs, base, other, "solver_s"),
                    "compile_s": pair_ratios(runs, base, other, "compile_s"),
                    "solver_chosen_s": pair_ratios(
                        [{**r, "solver_chosen_s": r.get("solver_chosen_s", r.get("solver_s"))}
                         for r in runs], base, other, "solver_chosen_s"),
                }
        results["instances"].append({**inst, "describe": desc, "runs": runs, "summary": summ,
                                     "repeats": reps,
                                     "pairs": pairs, "loadavg": [load0, os.getloadavg()]})
        with open(a.out, "w") as f:
            json.dump(results, f, indent=1, sort_keys=True)

    # Probe: the KKT solver's share on small problems (faer multithreaded vs one thread
    # vs QDLDL), Clarabel direct, same conic problem.
    probe = []
    for inst in [i for i in instances("quick", ["lyap", "hinf"]) if i["n"] in (5, 20)]:
        if a.only and inst["name"] not in set(a.only.split(",")):
            continue
        runs = []
        ptools = ["clarabel", "clarabel_faer1", "clarabel_qdldl"]
        if a.lmi:
            ptools += ["lmi", "lmi_faer1", "lmi_qdldl"]
        for k in range(repeats):
            for t in ptools:
                if t.startswith("lmi"):
                    extra = {"lmi": (), "lmi_faer1": ("--option", "threads=1"),
                             "lmi_qdldl": ("--option", "direct_solver=qdldl")}[t]
                    r = run_lmi(a.lmi, inst, timeout, t, extra)
                else:
                    r = run_peer(a.python, t, inst, timeout)
                r["rep"] = k
                runs.append(r)
        probe.append({"instance": inst["name"], "summary": summarize(inst, runs, ptools)})
        print(f"probe {inst['name']}: " + ", ".join(
            f"{t} {v['solver_s']:.4f} s" for t, v in probe[-1]["summary"].items()), flush=True)
    results["probe_ldl"] = probe
    with open(a.out, "w") as f:
        json.dump(results, f, indent=1, sort_keys=True)

    if not a.no_sim and a.gms_bench:
        print("simulator", flush=True)
        sim_reps = a.sim_repeats or (3 if mode == "full" else 2)
        results["sim"] = {"runs": run_sim(a.gms_bench, a.python, sim_reps, max(timeout, 900.0)),
                          "accuracy": run_sim_accuracy(a.python, 1800.0)}
    if SERVER is not None:
        SERVER.close()
    results["finished"] = datetime.datetime.now().isoformat(timespec="seconds")
    with open(a.out, "w") as f:
        json.dump(results, f, indent=1, sort_keys=True)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
