// An option with a value it does not take.
option direct_solver = mumps;
option max_iter = 2.5;
var x: scalar;
minimize x;
//~ E0209 @2:24 bad value for option `direct_solver`: expected one of `faer`, `qdldl`, `auto`
//~ E0209 @3:19 bad value for option `max_iter`: expected an integer >= 0
