// The same name defined twice.
param a = 1;
var a: scalar;
minimize a;
//~ E0201 @3:5 `a` is defined twice
