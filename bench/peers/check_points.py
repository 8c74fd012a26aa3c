"""Are the peers' GMS answers feasible?  Solve the GMS problem with CVXPY + Clarabel (the
same model and margins the harness uses), then evaluate every constraint at the
returned point in original units, in float64 with numpy's symmetric eigensolver:

    python -m peers.check_points bench/data/gms_n001.json [more files]

For each strict LMI `sign·M ⪰ shift` the report gives λ_min(sign·M − shift) and the
same relative to the largest entry magnitude of M (the scale the solver's tolerances
act on), the objective, and CVXPY's status.  A negative λ_min means the point violates
the constraint as posed; `lmi` rejects such a point (its verification, lmi-solver/src/
verify.rs) and that is why its objective can be higher.
"""

import json
import sys
import warnings

import numpy as np

warnings.filterwarnings("ignore", category=UserWarning)


def main(paths):
    import cvxpy as cp

    from peers import backends, models
    from peers.worker import direct_program, load

    for path in paths:
        data = load(path, "")
        margins = direct_program("gms", data).margin_matrices()
        be = backends.CvxpyBackend(margins)
        posed = []
        orig = be._lmi

        def record(name, m, sign, strict, orig=orig):
            posed.append((name, m, sign, margins.get(name) if strict else None))
            orig(name, m, sign, strict)

        be._lmi = record
        models.FAMILIES["gms"](be, data)
        prob = be.problem()
        prob.solve(solver=cp.CLARABEL)
        out = {"file": path, "status": str(prob.status), "objective": float(prob.value),
               "constraints": []}
        for name, m, sign, shift in posed:
            v = np.atleast_2d(np.asarray(sign * m.value, dtype=float))
            scale = float(np.max(np.abs(v))) or 1.0
            s = 0.0 if shift is None else (shift if np.isscalar(shift) else np.asarray(shift))
            w = v - s
            lam = float(np.min(np.linalg.eigvalsh((w + w.T) / 2)))
            out["constraints"].append({"name": name, "lambda_min": lam,
                                       "relative": lam / scale, "scale": scale})
        worst = min(out["constraints"], key=lambda c: c["relative"])
        out["worst"] = worst["name"]
        print(json.dumps(out, indent=1, sort_keys=True))


if __name__ == "__main__":
    main(sys.argv[1:])
