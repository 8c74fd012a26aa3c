// A `*` block whose mirror does not fit its place: the block structure is not
// symmetric (block row 2 is 1 high, block column 2 is 2 wide). This used to index out
// of bounds in the elaborator (a panic); a smaller mismatch was zero-padded silently.
var x: scalar;
lmi c: [[0;1], I; *, 0] >= 0;
minimize x;
//~ E0306 @5:19 block (2, 1) `*` mirrors block (1, 2), so it is 2x2, but its place is 1x1
