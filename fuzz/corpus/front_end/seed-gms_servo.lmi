// GMS servo design — the reference spec, written with constructs.
//
// K. Khayati, "On position control using GMS-model-based friction compensation and
// velocity reduced-order observer for servo-systems - LMI approach": position control
// of a mass with N-element GMS friction, a reduced-order velocity observer (gain kappa)
// and a full-order LTI compensator (Ac, Bc, Cc, Dc) from y = (e_x, e_v) to
// u = (u_e, u_z1..u_zN), designed from the multi-objective conditions (23), (28)-(33)
// with the common Lyapunov matrices (34), made linear by the change of variables
// (35)-(37). `specs/gms_servo_literal.lmi` transcribes the printed LMIs (39)-(46)
// block by block; this file re-derives them from (23), (28)-(33) and Proposition 1:
//  - `synth K: outfb(A, B, C)` is Eq. (35)-(37): K.X = [Q, I; I, P] (39), K.A the
//    transformed closed-loop matrix, K.B(.)/K.C(.)/K.D(.) the transformed input, output
//    and feedthrough matrices of a channel;
//  - `synth L: pgain(-b/m, -1/m)` is the observer loop A_o = -(b + kappa)/m of (15) with
//    its scalar Lyapunov variable pi and iota = pi*kappa (the paper's second change of
//    variables): L.A = pi*A_o, L.S(M0, M1) = pi*(M0 + kappa*M1).
// Where the printed LMIs disagree with this derivation the literal spec says so
// (corrections C1-C7); here every block comes from the derivation:
//  - B_omega = [B_z, B_d] (C1), the 1/m coefficient in the observer disk (C2),
//    -rho1*I_N and -rho2 (C3, C4), Dh in the (4,3) block of (23) (C5), 0_{2,N+1} (C6);
//  - the SPR condition (23) is used in its exact equality form (25)-(27) — the
//    solver-side reduction of a structurally zero block gives the same — instead of the
//    paper's epsilon approximation -eps*I_N (C7).
//
// Data: Section 5 (N = 1, m = 1, b = 0.4, gamma = 1e5, delta = sqrt(1e5), ks = 5,
// r = 10, r_o = 20, zeta_o = 10, Lambda = 1e10); alpha = (1, 1, 1) (not printed).
// INFEASIBLE here and for any r <= 296.2 (docs/gms/infeasibility.md): with psi =
// Gamma/Delta - b/m and kappa = iota/pi, (25)-(27), (42) and (45) require
// (psi - kappa/m)(psi + b/m - r) < r(b + kappa)/m with kappa < m*r_o - b, and here the
// left side is >= 90 713, the right side < 200. `lmi solve` proves it (exit 3, exact
// certificate) and names the conflict lyap, spr25, spr2627, obs_disk, pos_disk.
// Feasible variants (controllers verified by the analysis): r = 2000 is shown optimal
// at 6985.41; r = 400 at 7189.947, 0.080 % above the audit's bracket of the strict
// optimum [7177.169, 7184.263] (the margin's D taken from the design's entry sizes).

param N = 1;
param m = 1;
param b = 0.4;
param gamma = 1e5*ones(N, 1);
param delta = sqrt(1e5)*ones(N, 1);
param ks = 5;
param r = 10;
param r_o = 20;
param zeta_o = 10;
param Lambda = 1e10;
param alpha = [1; 1; 1];

option margin = 1e-6;

// The positioning error dynamics (17)-(18): x' = A x + B u + ..., y = C x + Dv v~.
param A = [0, 1; 0, 0];
param B = [0, zeros(1, N); -1/m, zeros(1, N)];
param C = [1, 0; ks, 1];
param Bv = [0; b/m];
param Dv = [0; 1];
param Bd = [0; 1/m];
param Bz = [-(1/m)*delta'; (b/m^2)*delta' - (1/m)*gamma'];   // Bv*Doz + B_gamma + A*B_delta
param Doz = (1/m)*delta';
param E = [zeros(N, 1), eye(N)];
param Lam = Lambda*eye(N);

synth K: outfb(A, B, C) vars (P, Q, Ah, Bh, Ch, Dh);         // (35)-(37)
synth L: pgain(-b/m, -1/m) vars (pi, iota);                  // A_o = -(b + kappa)/m, iota = pi*kappa

var rho1, rho2, rho3: scalar;

// The overall linear loop (Sigma_L) of Proposition 1 with Lyapunov diag(P~, pi), from
// -z~ to Lambda*u_z, in transformed coordinates:
let AL = [K.A, K.B(Bv, Dv); zeros(1, 4), L.A];
let BL = [K.B(Bz, zeros(2, N)); L.S((1/m)*gamma' - (b/m^2)*delta', -(1/m^2)*delta')];
let CL = Lam*E*[K.C(zeros(N + 1, 2), eye(N + 1)), K.D(zeros(N + 1, 1), eye(N + 1), Dv)];

minimize alpha[1]*rho1 + alpha[2]*rho2 + alpha[3]*rho3;      // (38)

lmi lyap: K.X > 0;                                            // (39): P~ > 0
lmi pi_pos: L.X > 0;                                          // pi > 0
lmi spr25: AL + AL' < 0;                                      // (23) = (25)-(27)
lmi spr2627: BL' == CL;
lmi obs_rate: halfplane(L.X, L.A, zeta_o) < 0;                // (28) -> (41)
lmi obs_disk: disk(L.X, L.A, 0, r_o) < 0;                     // (29) -> (42)
lmi obs_hinf_z: hinf(L.A, L.S((1/m)*gamma' - (b/m^2)*delta', -(1/m^2)*delta'), 1, Doz, rho1) < 0;   // (30) -> (43)
lmi obs_hinf_d: hinf(L.A, L.S(-1/m, 0), 1, 0, rho2) < 0;     // (31) -> (44)
lmi pos_disk: disk(K.X, K.A, 0, r) < 0;                       // (32) -> (45)
lmi pos_hinf: hinf(K.A, K.B([Bz, Bd], zeros(2, N + 1)), K.C(C, zeros(2, N + 1)), zeros(2, N + 1), rho3) < 0;   // (33) -> (46)
