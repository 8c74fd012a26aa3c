// The square of a variable.
var t: scalar;
minimize t*t;
//~ E0400 @3:10 quadratic in `t`: this is not an LMI
