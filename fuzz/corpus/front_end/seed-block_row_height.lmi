// Blocks of one block row with different heights.
param B = [1; 2; 3];
var P: sym(2);
lmi c: [P, B; B', 1] > 0;
//~ E0303 @4:12 block row 1 has inconsistent heights: block (1, 1) `P` has 2 rows, block (1, 2) `B` has 3
