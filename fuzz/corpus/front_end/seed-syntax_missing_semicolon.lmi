// A statement without its `;`.
param a = 1
param b = 2;
var x: scalar;
minimize x + a + b;
//~ E0100 @3:1 expected `;`, `[` or an operator, found `param`
