// A supplied value of the wrong shape.
//@ set G=[1, 2, 3]
param G: matrix(2, 2);
var P: sym(2);
lmi c: G'*P + P*G <= 0;
//~ E0312 @--set G:1:1 param `G` is declared 2x2, but the supplied value is 1x3
