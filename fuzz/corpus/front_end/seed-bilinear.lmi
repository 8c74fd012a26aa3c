// A product of two variables: a BMI, not an LMI.
param A = [0, 1; -2, -3];
var P: sym(2);
var Ac: full(2, 2);
lmi c: P*Ac + Ac'*P < 0;
//~ W0001 @2:7 param `A` is never used
//~ E0400 @5:8 bilinear in `P` and `Ac`: this is a BMI, not an LMI
//~ E0400 @5:15 bilinear in `Ac` and `P`: this is a BMI, not an LMI
