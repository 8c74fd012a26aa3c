// A non-symmetric expression used as an LMI.
param A = [0, 1; -2, -3];
var P: sym(2);
lmi c: A*P < 0;
//~ E0308 @4:8 LMI `c` is not symmetric: at entry (1, 2) the coefficient of `P[1,1]` is 0, at entry (2, 1) it is -2
