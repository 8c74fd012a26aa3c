// A `*` whose mirror block does not exist.
var P: sym(2);
var K: full(2, 1);
lmi c: [P, *] == 0;
//~ W0001 @3:5 variable `K` is never used
//~ E0306 @4:12 `*` at block (1, 2) has no mirror block (2, 1)
