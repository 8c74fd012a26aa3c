// Full-order H-infinity output feedback, minimising gamma.
//
// Problem: for the generalized plant x' = A x + B1 w + B2 u, z = C1 x + D11 w + D12 u,
// y = C2 x + D21 w (D22 = 0), find a full-order controller minimising the H-infinity
// norm of the closed loop from w to z.
// Formulation: the bounded real lemma on the closed loop with the linearizing change of
// controller variables (Gahinet & Apkarian 1994; Scherer, Gahinet & Chilali 1997, the
// reference paper's [7]): `synth K: outfb(A, B2, C2)` gives X~ = K.X and the transformed
// closed-loop matrices; the BRL `hinf(K.A, K.B(B1, D21), K.C(C1, D12), K.D(..), g) < 0`
// with X~ > 0 is necessary and sufficient.
// Expected result: g equals the optimal H-infinity norm gamma* from the two-Riccati
// characterisation (Doyle, Glover, Khargonekar & Francis 1989), approached from above;
// tests/data/plants/*.json store gamma* computed with SLICOT (see its README) and the
// tests compare to 1e-5 relative (tests/reuse_designs.rs, which lists the plants that do
// not reach it and why). The default data is a double integrator with regular D12, D21;
// it is not one of the stored plants (measured optimum: g = 2.613127).
param A = [0, 1; 0, 0];
param B1 = [0, 0; 1, 0];
param B2 = [0; 1];
param C1 = [1, 0; 0, 0];
param C2 = [1, 0];
param D11 = [0, 0; 0, 0];
param D12 = [0; 1];
param D21 = [0, 1];

option margin = 1e-7;

synth K: outfb(A, B2, C2) vars (P, Q, Ah, Bh, Ch, Dh);
var g: scalar;

minimize g;
lmi lyap: K.X > 0;
lmi perf: hinf(K.A, K.B(B1, D21), K.C(C1, D12), K.D(D11, D12, D21), g) < 0;
