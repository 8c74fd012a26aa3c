// `--set a=A`: an override is evaluated where its param is declared, so it cannot use
// a param declared after it, nor the param itself.
//@ set a=A
//@ set b=b
param a = 3;
param A = [0, 1; -2, -a];
var P: sym(2);
lmi pos: P >= eye(2);
lmi lyap: A'*P + P*A <= -eye(2);
param b = 1;
lmi uses_b: P >= b*eye(2);
//~ E0208 @--set a:1:1 `A` is declared after `a`, so `--set a` cannot use it
//~ E0208 @--set b:1:1 the value of `--set b` uses `b` itself
