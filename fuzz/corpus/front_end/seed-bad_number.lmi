// A literal that does not fit a double.
param a = 1e999;
var x: scalar;
minimize a*x;
//~ E0102 @2:11 number `1e999` is out of range
