// H2-optimal state feedback in X-form (Y = inverse of the Lyapunov matrix), the way
// the prelude's constructs read with `statefb`: K.A = A*Y + B2*W, K.C(C1, D12) = C1*Y + D12*W.
// Plant: x' = -x + w + u, z = [x; u]. By hand (Riccati): A'X + XA - X B2 B2' X + C1'C1 = 0
// is -2X - X^2 + 1 = 0, X = sqrt(2) - 1; the optimal K = -B2'X = 1 - sqrt(2) = -0.4142136,
// and ||G||_2^2 = B1' X B1 = sqrt(2) - 1 = 0.4142136 (the minimal tr(Z)).
param A = -1;
param B1 = 1;
param B2 = 1;
param C1 = [1; 0];
param D12 = [0; 1];
synth K: statefb(A, B2) vars (Y, W);
var Z: sym(2);
option margin = 1e-8;
minimize tr(Z);
lmi lyap: K.X > 0;
lmi h2_a: h2_lyap(K.A, B1') < 0;
lmi h2_b: h2_gram(K.X, K.C(C1, D12)', Z) > 0;
