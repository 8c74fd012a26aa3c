// `--set alpha=[1;1;x]`: an unknown name inside a matrix override.
//@ set alpha=[1;1;x]
param alpha: vector(3) = [1; 1; 1];
var P: sym(3);
lmi pos: P >= diag(alpha);
//~ E0200 @--set alpha:1:6 expected a constant expression, found unknown name `x`
