// `=` where the equality relation `==` is meant.
var x: scalar;
lmi c: x = 1;
//~ E0100 @3:10 expected `(`, `[`, a relation (`>`, `>=`, `<`, `<=`, `==`) or an operator, found `=`
