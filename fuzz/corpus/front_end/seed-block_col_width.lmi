// Blocks of one block column with different widths.
var P: sym(2);
var K: full(1, 3);
lmi c: [P, *; K, 1] > 0;
//~ E0304 @4:15 block column 1 has inconsistent widths: block (1, 1) `P` has 2 columns, block (2, 1) `K` has 3
