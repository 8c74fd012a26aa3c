// A matrix indexed with a single index.
param A = [1, 2; 3, 4];
var x: scalar;
lmi c: x > A[2];
minimize x;
//~ E0309 @4:12 a 2x2 matrix needs two indices
