// A name used before its definition.
var x: scalar;
lmi c: x > a;
param a = 1;
minimize x;
//~ E0208 @3:12 `a` is used before its definition
//~ W0001 @4:7 param `a` is never used
