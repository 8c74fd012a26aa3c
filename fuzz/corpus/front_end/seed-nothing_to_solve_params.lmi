// Only params (and an unused variable): no constraint and no objective.
param a = 3;
param A = [0, 1; -2, -a];
var P: sym(2);
//~ E0314 @2:1 expected at least one constraint or an objective, found none
//~ W0001 @3:7 param `A` is never used
//~ W0001 @4:5 variable `P` is never used
