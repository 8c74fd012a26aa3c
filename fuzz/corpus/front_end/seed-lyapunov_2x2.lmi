// A 2x2 Lyapunov problem solved on paper.
// A = diag(-1, -2): minimize tr(P) s.t. A'P + PA <= -I, P >= 0.
// With P = [p, s; s, q]: A'P + PA = [-2p, -3s; -3s, -4q] <= -I holds iff
// [1 - 2p, -3s; -3s, 1 - 4q] <= 0, which at minimal trace gives s = 0, p = 1/2, q = 1/4:
// P = diag(1/2, 1/4), tr(P) = 3/4 (used by the solve tests as the reference).
param A = [-1, 0; 0, -2];
var P: sym(2);
minimize tr(P);
lmi lyap: A'*P + P*A <= -I;
lmi pos: P >= 0;
