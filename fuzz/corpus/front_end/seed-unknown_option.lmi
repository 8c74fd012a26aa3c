// A misspelt option.
option margn = 1e-6;
var x: scalar;
minimize x;
//~ E0206 @2:8 unknown option `margn`
