// `--set a=inf`: `inf` is not a name of the language (values must be finite).
//@ set a=inf
param a = 3;
param A = [0, 1; -2, -a];
var P: sym(2);
lmi pos: P >= eye(2);
lmi lyap: A'*P + P*A <= -eye(2);
//~ E0200 @--set a:1:1 expected a constant expression, found unknown name `inf`
