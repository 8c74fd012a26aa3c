// Coefficients spanning many orders of magnitude.
var x, y: scalar;
option margin = 1e-6;
lmi c: [1e10*x, *; 1, 1e-3*y] > 0;
minimize x + y;
//~ W0003 @4:5 constraint `c` is badly scaled: its coefficients range from 0.001 to 10000000000 (ratio 10000000000000)
