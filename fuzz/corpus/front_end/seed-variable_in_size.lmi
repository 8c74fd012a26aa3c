// A size must be a constant.
var n: scalar;
var P: sym(n);
minimize n;
//~ W0001 @3:5 variable `P` is never used
//~ E0202 @3:12 a size must be constant, but `n` depends on a decision variable
