// The servo design of specs/gms_servo.lmi with a LuGre friction observer in place of the
// GMS one (the reference paper's refs. [2], [3]: Canudas de Wit, Olsson, Astrom &
// Lischinsky 1995; Canudas de Wit & Lischinsky 1997).
//
// LuGre: z' = v - sigma0 |v| z / g(v), F_f = sigma0 z + sigma1 z' + sigma2 v, with the
// observer z^' = v^ - sigma0 |v^| z^ / g(v^) - u_z. Its estimation error obeys
// z~' = -phi(v^) z~ + u_z + omega_z with phi = sigma0 |v^| / g(v^) >= 0: exactly the
// passive error dynamics (11)-(13) of the GMS design with one element, and the friction
// error (14) becomes sigma0 z~ + sigma1 z~' + sigma2 v~. The multi-objective LMI design
// (23), (28)-(33) therefore carries over with N = 1 and
// (gamma, delta, b) = (sigma0, sigma1, sigma2); only the friction model behind phi and
// omega_z differs, and it does not enter the LMIs. The constructs allow it directly.
// Data: the classic LuGre values (Canudas de Wit et al. 1995): sigma0 = 1e5 N/m,
// sigma1 = sqrt(1e5) N s/m, sigma2 = 0.4 N s/m (the reference paper's Section 5 uses the
// same numbers for its mono-stage GMS model), with the design data of Section 5.
// Expected result: the same verdict and optimum as specs/gms_servo.lmi at N = 1 (a test
// checks this).

param m = 1;
param sigma0 = 1e5;
param sigma1 = sqrt(1e5);
param sigma2 = 0.4;
param ks = 5;
param r = 10;
param r_o = 20;
param zeta_o = 10;
param Lambda = 1e10;
param alpha = [1; 1; 1];

option margin = 1e-6;

param A = [0, 1; 0, 0];
param B = [0, 0; -1/m, 0];
param C = [1, 0; ks, 1];
param Bv = [0; sigma2/m];
param Dv = [0; 1];
param Bd = [0; 1/m];
param Bz = [-sigma1/m; (sigma2/m^2)*sigma1 - sigma0/m];
param Doz = sigma1/m;
param E = [0, 1];

synth K: outfb(A, B, C) vars (P, Q, Ah, Bh, Ch, Dh);
synth L: pgain(-sigma2/m, -1/m) vars (pi, iota);
var rho1, rho2, rho3: scalar;

let AL = [K.A, K.B(Bv, Dv); zeros(1, 4), L.A];
let BL = [K.B(Bz, zeros(2, 1)); L.S(sigma0/m - (sigma2/m^2)*sigma1, -sigma1/m^2)];
let CL = Lambda*E*[K.C(zeros(2, 2), eye(2)), K.D(zeros(2, 1), eye(2), Dv)];

minimize alpha[1]*rho1 + alpha[2]*rho2 + alpha[3]*rho3;

lmi lyap: K.X > 0;
lmi pi_pos: L.X > 0;
lmi spr25: AL + AL' < 0;
lmi spr2627: BL' == CL;
lmi obs_rate: halfplane(L.X, L.A, zeta_o) < 0;
lmi obs_disk: disk(L.X, L.A, 0, r_o) < 0;
lmi obs_hinf_z: hinf(L.A, L.S(sigma0/m - (sigma2/m^2)*sigma1, -sigma1/m^2), 1, Doz, rho1) < 0;
lmi obs_hinf_d: hinf(L.A, L.S(-1/m, 0), 1, 0, rho2) < 0;
lmi pos_disk: disk(K.X, K.A, 0, r) < 0;
lmi pos_hinf: hinf(K.A, K.B([Bz, Bd], zeros(2, 2)), K.C(C, zeros(2, 2)), zeros(2, 2), rho3) < 0;
