// An LMI on a non-square matrix.
var K: full(2, 3);
lmi c: K > 0;
//~ E0307 @3:8 LMI `c` is not square: its matrix is 2x3
