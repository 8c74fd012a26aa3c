// `--set a=-e3`, a typo for `-1e3`: `e3` is an unknown name in the override, a located
// error (it used to become an error value that silently dropped `lyap`).
//@ set a=-e3
param a = 3;
param A = [0, 1; -2, -a];
var P: sym(2);
lmi pos: P >= eye(2);
lmi lyap: A'*P + P*A <= -eye(2);
//~ E0200 @--set a:1:2 expected a constant expression, found unknown name `e3`
