// Adding matrices of different shapes.
var P: sym(2);
var Q: sym(3);
lmi c: P + Q > 0;
//~ E0300 @4:8 shape mismatch in `+`: left is 2x2, right is 3x3
