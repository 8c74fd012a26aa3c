def f(x) = f(x) + f(x);
var x: scalar;
lmi c: f(x) > 0;
