// A size that is not a positive integer.
param n = 2.5;
var P: sym(n);
minimize tr(P);
//~ E0403 @3:12 a size must be a positive integer, found 2.5
