// An LMI without a name: `P` is read as the name, then `:` is missing.
var P: sym(2);
lmi P > 0;
//~ E0100 @3:7 expected `(` or `:`, found `>`
