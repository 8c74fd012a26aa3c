// The two sides of an equality have different shapes.
param C = [1, 2; 3, 4];
var K: full(2, 3);
lmi c: K == C;
//~ E0302 @4:8 the two sides of this constraint have different shapes: left is 2x3, right is 2x2
