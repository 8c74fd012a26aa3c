// Block rows with different numbers of blocks.
var P: sym(2);
lmi c: [P, P; P] > 0;
//~ E0310 @3:15 block row 2 has 1 block, but block row 1 has 2
