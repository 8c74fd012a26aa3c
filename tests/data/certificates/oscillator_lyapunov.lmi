// Issue 13: a lightly damped oscillator x'' + 2ζx' + x = 0 with ζ = 1e-9. A is Hurwitz
// (eigenvalues −ζ ± i·√(1 − ζ²)), so by Lyapunov's theorem the strict LMIs below are
// feasible. By hand, A'P + PA = −I with P = [p, s; s, q] reads −2s = −1,
// p − q − 2ζs = 0, 2s − 4ζq = −1: s = 1/2, q = 1/(2ζ) = 5e8, p = q + ζ, so
// P ≈ 5e8·I (norm 5e8), and any positive multiple of it is a solution as well.
// The solver may call this infeasible; it must never be reported as proved.
param zeta = 1e-9;
param A = [0, 1; -1, -2*zeta];
var P: sym(2);
lmi lyap: A'*P + P*A < 0;
lmi pos: P > 0;
