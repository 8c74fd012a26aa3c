// State feedback with a decay-rate region and an H-infinity bound.
//
// Problem: for x' = A x + B1 w + B2 u, z = C1 x + D11 w + D12 u, find u = K x minimising
// the H-infinity norm from w to z with every closed-loop pole satisfying Re s < -alpha.
// Formulation: X-form (Y = P^-1, W = K Y; Bernussou, Peres & Geromel 1989; Chilali &
// Gahinet 1996): `synth K: statefb(A, B2)` gives K.X = Y and K.A = A Y + B2 W; the
// half-plane region and the bounded real lemma in X-form share Y.
// Expected result: for alpha = 0 the optimum equals the optimal state-feedback
// H-infinity norm (one-Riccati characterisation, Doyle et al. 1989), stored as
// `hinf_sf_opt` in tests/data/plants/*.json; for alpha > 0 it is larger and the
// recovered K = W Y^-1 is verified to place all poles left of -alpha.
// Centring: with the default data (double integrator, w1 entering with u, z = (x1, u))
// the optimum g = 1 is an infimum that no finite gain attains. At DC, x1' = x2 = 0 and
// x2' = w1 + u = 0 force u = -w1 for every stabilising K, so ||T||_inf >= 1, and the
// norm tends to 1 only as the gain grows without bound: the plain optimum recovers
// K ~ -[4.7e6, 8.1e6] (a pole at -8e6), whose closed-loop H-infinity norm cannot even be
// certified by the Hamiltonian check. `centre = 1e-2` re-solves within 1 % of the
// optimum (g <= 1.01) maximising the strict margins: K ~ -[139, 237], closed-loop norm
// 1.0023 < 1.01, verified in original coordinates. The report shows both the optimum
// and the centred g; `--option centre=0` gives the plain optimum.
param A = [0, 1; 0, 0];
param B1 = [0, 0; 1, 0];
param B2 = [0; 1];
param C1 = [1, 0; 0, 0];
param D11 = [0, 0; 0, 0];
param D12 = [0; 1];
param alpha = 0.5;

option margin = 1e-7;
option centre = 1e-2;

synth K: statefb(A, B2) vars (Y, W);
var g: scalar;

minimize g;
lmi lyap: K.X > 0;
lmi rate: halfplane(K.X, K.A, alpha) < 0;
lmi perf: hinf(K.A, B1, K.C(C1, D12), D11, g) < 0;
