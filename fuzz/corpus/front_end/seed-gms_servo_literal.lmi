// GMS servo design, literal transcription of the LMIs (39)-(46) of
// K. Khayati, "On position control using GMS-model-based friction compensation and
// velocity reduced-order observer for servo-systems - LMI approach".
//
// The problem: a mass m with N-element GMS friction, a reduced-order velocity observer
// with gain kappa and a full-order LTI compensator (Ac, Bc, Cc, Dc) from
// y = (e_x, e_v) to u = (u_e, u_z1..u_zN). The bilinear conditions (23), (28)-(33) are
// made linear by the change of variables (35)-(37) (P, Q, Ah, Bh, Ch, Dh, and
// iota = pi*kappa), giving the LMIs (39)-(46) with objective (38).
//
// Block by block as printed, with these corrections (each derived from (23), (28)-(33)
// and Proposition 1; `specs/gms_servo.lmi` writes the same design with constructs):
//  C1  B_omega: printed as (B_z + B_d) under (46) but as (B_z B_d) in (33). B_z is
//      2xN and B_d 2x1, so the sum only conforms for N = 1 and is not the input matrix
//      of omega_inf = ((-z)', omega_d)'. Adopted: the concatenation [B_z, B_d].
//  C2  (42): printed (b/m) pi + (2/m) iota. From (29) the block is -pi*A_o with
//      A_o = -(b + kappa)/m, i.e. (b/m) pi + (1/m) iota. Adopted: 1/m.
//  C3  (43): printed +rho1*I_N in the (2,2) block. (30) has -rho1*I_N (a bounded-real
//      LMI needs -rho I there; with +rho1 the LMI cannot hold since its (2,2) block
//      must be negative definite). Adopted: -rho1*I_N.
//  C4  (44): printed +rho2 in the (2,2) block; (31) has -rho2. Adopted: -rho2.
//  C5  (40): printed "a_N1 - Lambda E D D_v" in the (4,3) block. (23) has
//      pi B_oz' - Lambda C_uv with C_uv = E D_c D_v, and D_c = Dh by (37). Adopted:
//      a_N1 - Lambda*E*Dh*Dv.
//  C6  (46): printed 0_2 in the (4,3) block. The block maps omega_inf (N+1 inputs) to
//      y (2 outputs): 0_{2,N+1}. Adopted: zeros(2, N+1).
//  C7  (40) carries -eps*I_N where (23) has 0_N, with (23) non-strict and (40) strict:
//      the paper's epsilon approximation of semi-definiteness. Transcribed as printed
//      (eps = 1e-11); the construct spec uses the exact equality form (25)-(27) instead.
//
// Data: Section 5 (N = 1, m = 1, b = 0.4, gamma = 1e5, delta = sqrt(1e5), ks = 5,
// r = 10, r_o = 20, zeta_o = 10, eps = 1e-11, Lambda = 1e10). The weights alpha are not
// printed: alpha = (1, 1, 1). Result: see the note at the end and README ("The reference design").

param N = 1;
param m = 1;
param b = 0.4;
param gamma = 1e5*ones(N, 1);           // Gamma = (gamma_1 .. gamma_N)'
param delta = sqrt(1e5)*ones(N, 1);     // Delta = (delta_1 .. delta_N)'
param ks = 5;
param r = 10;
param r_o = 20;
param zeta_o = 10;
param eps = 1e-11;
param Lambda = 1e10;                     // Lambda = Lambda*I_N
param alpha = [1; 1; 1];

option margin = 1e-6;

// Plant (17)-(18) and Proposition 1.
param A = [0, 1; 0, 0];
param B = [0, zeros(1, N); -1/m, zeros(1, N)];
param Bv = [0; b/m];
param Bgam = [zeros(1, N); -(1/m)*gamma'];
param Bdel = [zeros(1, N); -(1/m)*delta'];
param Bd = [0; 1/m];
param C = [1, 0; ks, 1];
param Dv = [0; 1];
param Doz = (1/m)*delta';
param Bz = Bv*Doz + Bgam + A*Bdel;
param E = [zeros(N, 1), eye(N)];
param Lam = Lambda*eye(N);
param Bw = [Bz, Bd];                     // correction C1

// Decision variables: (35)-(37) and iota = pi*kappa.
var P, Q: sym(2);
var Ah, Bh: full(2, 2);
var Ch, Dh: full(N + 1, 2);
var pi, iota: scalar;
var rho1, rho2, rho3: scalar;

let a11 = A*Q + Q*A' + B*Ch + (B*Ch)';
let a21 = Ah + (A + B*Dh*C)';
let a22 = P*A + A'*P + Bh*C + (Bh*C)';
let a31 = (Bv + B*Dh*Dv)';
let a32 = Bv'*P + Dv'*Bh';
let a41 = Bz' - Lam*E*Ch;
let a42 = Bz'*P - Lam*E*Dh*C;
let aN1 = (gamma/m - (b/m^2)*delta)*pi - (1/m^2)*delta*iota;

minimize alpha[1]*rho1 + alpha[2]*rho2 + alpha[3]*rho3;      // (38)

lmi lmi39: [Q, *; I, P] > 0;
lmi pi_pos: pi > 0;
lmi lmi40: [a11, *, *, *;
            a21, a22, *, *;
            a31, a32, -2*(b/m)*pi - (2/m)*iota, *;
            a41, a42, aN1 - Lam*E*Dh*Dv, -eps*eye(N)] < 0;          // C5, C7
lmi lmi41: 2*(-b/m + zeta_o)*pi - (2/m)*iota < 0;
lmi lmi42: [r_o*pi, *; (b/m)*pi + (1/m)*iota, r_o*pi] > 0;           // C2
lmi lmi43: [-2*(b/m)*pi - (2/m)*iota, *, *;
            aN1, -rho1*eye(N), *;
            1, (1/m)*delta', -rho1] < 0;                                // C3
lmi lmi44: [-2*(b/m)*pi - (2/m)*iota, *, *;
            -(1/m)*pi, -rho2, *;
            1, 0, -rho2] < 0;                                           // C4
lmi lmi45: [-r*Q, *, *, *;
            -r*I, -r*P, *, *;
            A*Q + B*Ch, A + B*Dh*C, -r*Q, *;
            Ah, P*A + Bh*C, -r*I, -r*P] < 0;
lmi lmi46: [a11, *, *, *;
            a21, a22, *, *;
            Bw', Bw'*P, -rho3*eye(N + 1), *;
            C*Q, C, zeros(2, N + 1), -rho3*eye(2)] < 0;                 // C1, C6

// Result (measured with `lmi solve`; tests/gms_literal.rs checks the claims marked [t]):
//  - As printed (eps = 1e-11, Lambda = 1e10): NOT verified, every attempt of the solver
//    strategy ends in NumericalError (exit code 4). (40) is feasible in exact arithmetic:
//    every point with (26)-(27) exact and (25) strict satisfies it. But its Schur
//    complement on the -eps*I_N block asks the last N rows [a41, a42, aN1 - Lambda E Dh
//    Dv], with coefficients up to 5e10, to vanish to about 1e-9 of the size of their
//    terms, which a double-precision interior-point solve does not reach.
//  - Lambda multiplies only the u_z rows of Ch and Dh, which appear nowhere else (the
//    u_z columns of B are zero). The feasible set and optimum in the other variables do
//    not depend on Lambda, which scales the recovered u_z gains by 1/Lambda.
//  - Scan: eps in {1e-11, 1e-9, ..., 1e-1, 1, 10, ..., 1e6}, Lambda in {1e-2, 1, 1e2,
//    1e4, 1e6, 1e8, 1e10}, option margin in {1e-6, 1e-7, 1e-8}: 273 solves. Only one is
//    verified: eps = 1e4, Lambda = 1, margin 1e-6 (objective 18834.02; eps = 1e3 and 1e5
//    are not). It is no variant of the design: at eps = 1e4, (40) no longer approximates
//    (23). Its SPR equality (26) is off by 30% (Lambda*E*Ch = (-2111, -70607) against
//    B_z' = (-316, -99874)).
//  - `lmi bisect --param eps` does not apply: a larger eps only relaxes (40), so no eps
//    gives an infeasibility certificate, and both ends of a range are "neither verified
//    nor certified infeasible".
//  - The verified variant is (23) as printed: `<= 0` in lmi40 with `--set eps=0`. The
//    solver's exact reduction of the zero diagonal block turns it into (25)-(27):
//    verified, objective 18777.97, the construct spec's optimum (18778.02) [t].
//  - Literal = construct, entry by entry, for N = 1, 2, 3, apart from the -eps*I_N block
//    (C7) [t]. For each correction the printed form gives: C1 does not compile (N = 1:
//    block heights in (46); N = 2: Bz + Bd); C2 differs by exactly (1/m)*iota; C3, C4 are
//    certified infeasible (+rho and -rho on one diagonal); C5 does not compile (`D` is
//    undefined); C6 is the same for N = 1 and does not compile for N >= 2 [t].
