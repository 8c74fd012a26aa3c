// A param declared without a value and not supplied.
param G: matrix(2, 2);
var P: sym(2);
lmi c: G'*P + P*G < 0;
//~ E0203 @2:7 param `G` has no value
