// The inverse of a singular matrix.
param A = [1, 2; 2, 4];
var P: sym(2);
lmi c: inv(A)*P + P*inv(A)' < 0;
//~ E0404 @4:12 `inv` of a singular matrix
//~ E0404 @4:25 `inv` of a singular matrix
