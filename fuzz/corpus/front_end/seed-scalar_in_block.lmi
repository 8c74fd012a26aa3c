// A nonzero scalar in a block whose place is a matrix.
var P: sym(2);
lmi c: [P, *; eye(2), 2] > 0;
lmi d: [P, 0; 0, P] + 3 > 0;
//~ E0313 @3:23 a scalar in block (2, 2), whose place is 2x2
//~ E0300 @4:8 shape mismatch in `+`: left is 4x4, right is 1x1
