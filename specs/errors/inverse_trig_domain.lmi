// `acos` of a number outside [-1, 1] has no real value (a damping ratio above 1).
param zeta = 2;
var P: sym(2);
param A = [0, 1; -2, -3];
lmi damping: sector(P, P*A, acos(zeta)) < 0;
lmi pos: P > 0;
//~ E0404 @5:34 `acos` of 2 is not a finite number
