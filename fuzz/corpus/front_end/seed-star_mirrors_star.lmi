// Two `*` that mirror each other.
var P, Q: sym(2);
lmi c: [P, *; *, Q] > 0;
//~ E0306 @3:12 `*` at block (1, 2) mirrors another `*`
