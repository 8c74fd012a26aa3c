// A product with mismatched inner dimensions.
param A = [1, 2, 3; 4, 5, 6];
var P: sym(2);
lmi c: A*P > 0;
//~ E0301 @4:8 shape mismatch in `*`: left is 2x3, right is 2x2
