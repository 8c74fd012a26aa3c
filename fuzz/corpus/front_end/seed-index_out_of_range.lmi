// Indexing past the end of a vector.
param v = [1; 2; 3];
var x: scalar;
lmi c: x > v[4];
minimize x;
//~ E0309 @4:14 index 4 is out of range: the matrix has 3 rows
