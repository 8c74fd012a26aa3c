#!/usr/bin/env python3
"""Merge a re-run of some families (a separate harness output) into the main results file.

    python bench/merge_rerun.py bench/out/results_gms.json --families gms \
        --commit 2035a7c --note "..." [--into bench/out/results.json]

The instances and skip entries of the named families in --into are replaced by those of the
re-run (with --instances, only the named instances); everything else (the other families, the KKT probe, the machine and spawn baselines,
the original command) is kept. A backup of --into is written next to it first
(results.before_<families>_rerun.json). The re-run is recorded in the list `reruns`
(families, command, finished, commit, load at start, note), which report.py prints.
"""
import argparse
import json
import os
import shutil


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("rerun", help="the harness output of the re-run")
    ap.add_argument("--families", required=True, help="comma-separated families to replace")
    ap.add_argument("--instances", help="comma-separated instance names: replace only these "
                                        "(of the named families), keep the family's others")
    ap.add_argument("--into", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "out", "results.json"))
    ap.add_argument("--commit", help="the commit the re-run's binaries were built from")
    ap.add_argument("--note", default="", help="free text, e.g. how the binaries were built")
    a = ap.parse_args()
    fams = a.families.split(",")
    with open(a.into) as f:
        base = json.load(f)
    with open(a.rerun) as f:
        new = json.load(f)
    only = set(a.instances.split(",")) if a.instances else None
    if base.get("mode") != new.get("mode") or base.get("repeats") != new.get("repeats"):
        raise SystemExit(f"mode/repeats differ: {base.get('mode')}/{base.get('repeats')} "
                         f"against {new.get('mode')}/{new.get('repeats')}")
    backup = os.path.join(os.path.dirname(a.into), f"results.before_{'_'.join(fams)}_rerun.json")
    if not os.path.exists(backup):
        shutil.copy2(a.into, backup)
    new_insts = [i for i in new["instances"]
                 if i["family"] in fams and (only is None or i["name"] in only)]
    if not new_insts:
        raise SystemExit(f"the re-run has no instances of {fams}")
    order = {i["name"]: k for k, i in enumerate(base["instances"])}
    newnames = {i["name"] for i in new_insts}
    kept = [i for i in base["instances"]
            if i["family"] not in fams or (only is not None and i["name"] not in newnames)]
    base["instances"] = sorted(kept + new_insts, key=lambda i: order.get(i["name"], len(order)))
    base["skipped"] = ([s for s in base.get("skipped", [])
                        if s["instance"] not in newnames
                        and (only is not None or not any(s["instance"].startswith(f + "_") for f in fams))]
                       + [s for s in new.get("skipped", []) if s["instance"] in newnames])
    for t in new.get("tools", []):
        if t not in base["tools"]:
            base["tools"].append(t)
    base.setdefault("reruns", []).append({
        "families": fams, "instances": sorted(newnames), "command": new.get("command"),
        "finished": new.get("finished"), "commit": a.commit, "note": a.note,
        "loadavg_at_start": (new.get("machine") or {}).get("loadavg_at_start"),
        "versions": new.get("versions"), "backup": os.path.basename(backup),
    })
    with open(a.into, "w") as f:
        json.dump(base, f, indent=1, sort_keys=True)
    print(f"merged {len(new_insts)} instances of {fams} into {a.into} (backup {backup})")


if __name__ == "__main__":
    main()
