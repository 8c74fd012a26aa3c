// A variable raised to a power.
var t: scalar;
lmi c: t^2 > 1;
minimize t;
//~ E0401 @3:8 power of a non-constant: the base depends on the variable `t`
