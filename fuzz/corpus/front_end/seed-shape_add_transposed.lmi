// Shapes that are transposes of each other.
param B = [1; 2];
var K: full(1, 2);
lmi c: B == K;
//~ E0302 @4:8 the two sides of this constraint have different shapes: left is 2x1, right is 1x2
