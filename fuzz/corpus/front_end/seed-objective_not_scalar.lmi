// The objective must be a scalar.
var P: sym(2);
lmi c: P > 0;
minimize P;
//~ E0405 @4:10 the objective must be a scalar, found 2x2
