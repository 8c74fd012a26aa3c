// Division by a variable.
var t, s: scalar;
lmi c: 1/t > s;
minimize s;
//~ E0401 @3:10 division by a non-constant: the divisor depends on the variable `t`
