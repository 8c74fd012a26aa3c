// An unknown change of variables.
param A = [0, 1; 0, 0];
param B = [0; 1];
param C = [1, 0];
synth K: outputfb(A, B, C) vars (P, Q, Ah, Bh, Ch, Dh);
//~ E0204 @5:10 unknown change of variables `outputfb`
