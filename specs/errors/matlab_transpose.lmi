// MATLAB's non-conjugating transpose `.'`: every matrix here is real, `'` is enough.
param A = [0, 1; -2, -3];
var P: sym(2);
lmi lyap: A.'*P + P*A < 0;
//~ E0100 @4:12 expected `(`, `[`, a relation (`>`, `>=`, `<`, `<=`, `==`) or an operator, found `.`
