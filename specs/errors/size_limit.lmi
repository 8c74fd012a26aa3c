// A product over the `max_terms` limit: A'*P with A dense 20x20 and P sym(20) costs
// 20^3 = 8000 coefficient operations (by hand), over the spec's own limit of 1000.
option max_terms = 1000;
param A = ones(20, 20);
var P: sym(20);
lmi lyap: P > 0;
lmi decay: A'*P*A < P;
//~ E0406 @7:12 too large: 8000 coefficient operations in one product, the limit is 1000
