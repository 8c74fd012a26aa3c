// A change of variables needs one name per introduced variable.
param A = [0, 1; 0, 0];
param B = [0; 1];
param C = [1, 0];
synth K: outfb(A, B, C) vars (P, Q);
//~ E0205 @5:31 `outfb` introduces 6 variables (P, Q, Ah, Bh, Ch, Dh), found 2 names
