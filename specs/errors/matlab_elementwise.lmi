// MATLAB's elementwise product `.*` does not exist: `*` is the matrix product.
var P: sym(2);
lmi pos: 2 .* P > 0;
//~ E0100 @3:12 expected `[`, a relation (`>`, `>=`, `<`, `<=`, `==`) or an operator, found `.`
