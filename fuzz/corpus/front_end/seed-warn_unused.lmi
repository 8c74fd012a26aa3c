// Unused names are warnings, not errors.
param unused_param = 3;
var x, y: scalar;
let z = 2*x;
lmi c: x >= 1;
minimize x;
//~ W0001 @2:7 param `unused_param` is never used
//~ W0001 @3:8 variable `y` is never used
//~ W0001 @4:5 name `z` is never used
