// An operator with no right operand.
param a = 1;
var x: scalar;
lmi c: x + > a;
//~ E0100 @4:12 expected an expression, found `>`
