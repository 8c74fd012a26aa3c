// A relative margin larger than an explicit small constant on the diagonal.
var x: scalar;
option margin = 1e-6;
lmi b: [x - 1e-12, 0; 0, 1] > 0;
minimize x;
//~ W0003 @4:5 constraint `b` is badly scaled: its coefficients range from 1e-12 to 1 (ratio 1000000000000)
//~ W0006 @4:5 the margin of `b` swamps its explicit constant -1e-12 in diagonal entry (1, 1): margin·scale = 1e-6
