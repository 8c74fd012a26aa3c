// A param value must not depend on a decision variable.
var x: scalar;
param a = 2*x;
minimize x;
//~ W0001 @3:7 param `a` is never used
//~ E0202 @3:13 a `param` value must be constant, but `x` depends on a decision variable
