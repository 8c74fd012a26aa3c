// Nearly symmetric constant data is averaged with a warning.
param S = [2, 1; 1.0000001, 2];
var t: scalar;
option margin = 1e-6;
lmi c: S + t*I > 0;
minimize t;
//~ W0002 @5:8 LMI `c` has nearly symmetric constant data: entries (1, 2) and (2, 1) differ by 9.999999006e-8 relative; they were averaged
