// An LMI whose off-diagonal blocks do not mirror each other.
var P: sym(2);
var X: full(2, 2);
lmi c: [P, X; X, P] > 0;
//~ E0308 @4:8 LMI `c` is not symmetric: at entry (1, 4) the coefficient of `X[1,2]` is 1, at entry (4, 1) it is 0
