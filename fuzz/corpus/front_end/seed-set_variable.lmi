// `--set a=P`: `P` is a decision variable (declared after `a`), not a constant.
//@ set a=P
param a = 3;
param A = [0, 1; -2, -a];
var P: sym(2);
lmi pos: P >= eye(2);
lmi lyap: A'*P + P*A <= -eye(2);
//~ E0202 @--set a:1:1 expected a constant expression, found the variable `P`
