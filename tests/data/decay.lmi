// Decay rate of x' = A x: A'P + PA + 2 alpha P < 0 with P > 0 is feasible iff
// alpha < -max Re eig(A) = 1 (A is triangular, eigenvalues -1 and -3).
param A = [-1, 2; 0, -3];
param alpha = 0.5;
var P: sym(2);
option margin = 1e-7;
lmi pos: P > eye(2);
lmi decay: A'*P + P*A + 2*alpha*P < 0;
