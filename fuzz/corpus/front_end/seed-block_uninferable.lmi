// An identity whose size nothing determines.
var P: sym(2);
lmi c: [P, 0; 0, I] > 0;
//~ E0305 @3:12 cannot infer the size of block (1, 2) `0`: block column 2 has no block of known size
