"""Independent check (numpy, not lmi's code) of the GMS r = 2000 controller:
Sigma_L built from the recovered controller as in specs/gms_servo.lmi (Proposition 1,
System frame), then (1) A_L Hurwitz, (2) C_L B_L > 0 (the KYP consequence
B_L' P B_L = C_L B_L for a strictly proper SPR loop), (3) Re G(jw) > 0 on a log grid,
(4) the pole disk |s| < r and the observer region of the closed loops."""
import json, sys
import numpy as np
v = json.load(open(sys.argv[1]))
r_disk = float(sys.argv[2]) if len(sys.argv) > 2 else 2000.0
K = v["controller"]["K"]; L = v["controller"]["L"]
Ac, Bc, Cc, Dc = (np.array(K[k]) for k in ("Ac", "Bc", "Cc", "Dc"))
kappa = L["K"][0][0]
N, m, b, gamma, delta, ks, Lam = 1, 1.0, 0.4, 1e5, np.sqrt(1e5), 5.0, 1e10
A = np.array([[0, 1], [0, 0]], float)
B = np.array([[0, 0], [-1 / m, 0]], float)
C = np.array([[1, 0], [ks, 1]], float)
Bv = np.array([[0], [b / m]]); Dv = np.array([[0], [1.0]])
Bz = np.array([[-(1 / m) * delta], [(b / m**2) * delta - (1 / m) * gamma]])
E = np.array([[0.0, 1.0]])
At = np.block([[A + B @ Dc @ C, B @ Cc], [Bc @ C, Ac]])
KB = lambda bw, dyw: np.vstack([bw + B @ Dc @ dyw, Bc @ dyw])
KC = lambda cz, dzu: np.hstack([cz + dzu @ Dc @ C, dzu @ Cc])
KD = lambda dzw, dzu, dyw: dzw + dzu @ Dc @ dyw
Ao = -(b + kappa) / m
LS = lambda m0, m1: m0 + m1 * kappa
AL = np.block([[At, KB(Bv, Dv)], [np.zeros((1, 4)), np.array([[Ao]])]])
BL = np.vstack([KB(Bz, np.zeros((2, N))), np.array([[LS((1 / m) * gamma - (b / m**2) * delta, -(1 / m**2) * delta)]])])
CL = Lam * E @ np.hstack([KC(np.zeros((N + 1, 2)), np.eye(N + 1)), KD(np.zeros((N + 1, 1)), np.eye(N + 1), Dv)])
ev = np.linalg.eigvals(AL)
print("eig(A_L):", np.sort_complex(ev))
print("A_L Hurwitz:", bool(np.all(ev.real < 0)), " max Re", ev.real.max())
print("C_L B_L =", (CL @ BL)[0, 0])
ws = np.logspace(-6, 9, 20001)
re = np.array([(CL @ np.linalg.solve(1j * w * np.eye(5) - AL, BL))[0, 0].real for w in ws])
k = int(np.argmin(re))
print(f"min Re G(jw) over {len(ws)} points in [1e-6, 1e9]: {re[k]:.6e} at w = {ws[k]:.4e}")
print("min w^2 Re G(jw) at the top of the grid:", (ws[-1] ** 2 * re[-1]))
print("Re G(jw) > 0 on the grid:", bool(np.all(re > 0)))
print("pole disk |s| < r for eig(At):", np.abs(np.linalg.eigvals(At)).max(), "<", r_disk)
print("observer pole:", Ao, "(region: Re < -10 and |s| < 20)")
