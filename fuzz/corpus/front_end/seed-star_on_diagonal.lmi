// A `*` on the block diagonal has nothing to mirror.
var P: sym(2);
var K: full(2, 2);
lmi c: [*, K; K', P] > 0;
//~ E0306 @4:9 `*` on the diagonal at block (1, 1) mirrors itself
