// Full-order H2 output feedback.
//
// Problem: for x' = A x + B1 w + B2 u, z = C1 x + D12 u, y = C2 x + D21 w (D11 = 0,
// D22 = 0), find a full-order controller minimising the H2 norm from w to z.
// Formulation: Scherer, Gahinet & Chilali (1997), Sec. IV-B, in the observability form:
// ||T||_2^2 < tr(Z) iff there are X~ > 0 and Z with
//   [He(A~), C~'; C~, -I] < 0,  [Z, B~'; B~, X~] > 0,  D~ = 0,
// written with the transformed closed-loop quantities of `synth K: outfb(A, B2, C2)`.
// Expected result: tr(Z) equals the optimal ||T||_2^2 from the two Riccati equations
// of H2 (LQG) control (Zhou, Doyle & Glover 1996, Ch. 14), approached from above;
// stored as `h2_opt` (the norm, not its square) in tests/data/plants/*.json.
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
var Z: sym(cols(B1));

minimize tr(Z);
lmi lyap: h2_lyap(K.A, K.C(C1, D12)) < 0;
lmi gram: h2_gram(K.X, K.B(B1, D21), Z) > 0;
lmi proper: K.D(D11, D12, D21) == 0;
