// Two independent syntax errors are both reported.
param a = (1 + ;
var x: scalar;
lmi c: x > ;
minimize x;
//~ E0100 @2:16 expected an expression, found `;`
//~ E0100 @4:12 expected an expression, found `;`
