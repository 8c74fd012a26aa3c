// A plant whose B does not match A.
param A = [0, 1; 0, 0];
param B = [0; 1; 2];
param C = [1, 0];
synth K: outfb(A, B, C) vars (P, Q, Ah, Bh, Ch, Dh);
lmi x: K.X > 0;
//~ E0311 @5:19 the plant matrix `B` must have 2 rows (as `A`), found 3x1
