// Issue 13, the form that was reported infeasible with exit code 3: the oscillator of
// `oscillator_lyapunov.lmi` (ζ = 1e-9) with the Lyapunov inequality normalised,
// A'P + PA ⪯ −I, P ⪰ 0. Feasible: P₀ ≈ 5e8·I below solves A'P + PA = −I (by hand,
// s = 1/2, q = 1/(2ζ) = 5e8, p = q + ζ), and every feasible P satisfies P ⪰ P₀
// (P − P₀ solves a Lyapunov equation with a PSD right-hand side), so every
// feasible point has |x|_inf ≥ q = 5e8: a valid radius bound is at most 5e8.
param zeta = 1e-9;
param A = [0, 1; -1, -2*zeta];
var P: sym(2);
lmi lyap: A'*P + P*A <= -eye(2);
lmi pos: P >= 0;
