// Mixed H2/H-infinity output feedback with a pole region.
//
// Problem (Scherer, Gahinet & Chilali 1997, the reference paper's [7], Sec. V): for
// x' = A x + B1 w + B2 u with a performance output z2 = C1 x + D12 u (H2 channel) and the
// same w -> z2 channel bounded in H-infinity by g_inf, find a full-order controller that
// minimises the H2 cost subject to ||T||_inf < g_inf and all closed-loop poles in the
// disk |s + q| < rd intersected with the half-plane Re s < -alpha.
// Formulation: one common Lyapunov matrix X~ for all objectives (the conservative
// multi-objective formulation of [7], as in the reference paper's (34)), with the
// constructs `h2_lyap`/`h2_gram`, `hinf`, `disk`, `halfplane` on the transformed
// closed-loop quantities of `synth K: outfb(A, B2, C2)`.
// Scaling of the H-infinity block: with a shared Lyapunov matrix P the scaling of each
// LMI matters. The H2 LMI here is the observability form, A'P + PA + C'C < 0. As in [7]
// (whose H-infinity and H2 LMIs carry the same -I block), the bounded real lemma is
// written so that it implies the H2 inequality: with -I on the output block and -g^2 I
// on the input block, [A'P + PA, PB, C'; B'P, -g^2 I, D'; C, D, -I] < 0 gives
// A'P + PA + C'C < 0. That is `hinf(A, B/s, s C, D, g) < 0` with s = sqrt(g): a
// congruence with diag(I, s I, I/s) turns it into the form above. The system
// (A, B/s, s C, D) has the same transfer function, so the report's Hamiltonian check of
// `perf` is still the closed-loop norm. The symmetric form `hinf(A, B, C, D, g)` forces
// A'P + PA + C'C/g < 0 with the same P, which does not imply the H2 LMI when g > 1; it is
// more conservative than [7]. With the data below it is certified infeasible at
// g_inf = 5 and feasible only above a threshold between 6.46 and 6.52 (`lmi bisect`),
// although the H-infinity and region LMIs alone are feasible down to g = 2.688.
// Expected result: feasible for every g_inf above the optimum of the H-infinity and
// region LMIs alone (2.688 for these data), because P and a large enough Z then satisfy
// the H2 LMIs too. tr(Z) bounds ||T||_2^2 from above. It is conservative (shared P), so
// no closed-form value exists. Independent checks: tr(Z) >= 6 sqrt(2) = 8.485, the
// optimal H2 cost of this plant without constraints (Riccati, by hand: X2 = Y2 =
// [sqrt 2, 1; 1, sqrt 2], h2^2 = tr(B1' X2 B1) + F2 Y2 F2' = sqrt 2 + 5 sqrt 2). The report
// verifies the recovered controller independently of the LMIs: poles in both regions,
// H-infinity norm below g_inf (Hamiltonian method), H2 norm below sqrt(tr Z)
// (Lyapunov). Measured with g_inf = 5: tr(Z) = 13.34, the controller's H2 norm 2.976,
// which is >= sqrt(6 sqrt 2) = 2.913, and its H-infinity norm 4.03
// (tests/reuse_designs.rs).
param A = [0, 1; 0, 0];
param B1 = [0, 0; 1, 0];
param B2 = [0; 1];
param C1 = [1, 0; 0, 0];
param C2 = [1, 0];
param D11 = [0, 0; 0, 0];
param D12 = [0; 1];
param D21 = [0, 1];
param g_inf = 5;
param q = 0;
param rd = 20;
param alpha = 0.2;

option margin = 1e-7;

synth K: outfb(A, B2, C2) vars (P, Q, Ah, Bh, Ch, Dh);
var Z: sym(cols(B1));

minimize tr(Z);
lmi lyap: K.X > 0;
lmi h2_a: h2_lyap(K.A, K.C(C1, D12)) < 0;
lmi h2_b: h2_gram(K.X, K.B(B1, D21), Z) > 0;
lmi proper: K.D(D11, D12, D21) == 0;
lmi perf: hinf(K.A, K.B(B1, D21) / sqrt(g_inf), sqrt(g_inf) * K.C(C1, D12), K.D(D11, D12, D21), g_inf) < 0;
lmi poles_disk: disk(K.X, K.A, -q, rd) < 0;
lmi poles_rate: halfplane(K.X, K.A, alpha) < 0;
