// Independent errors in one file are all reported.
param A = [0, 1; -2, -3];
var P: sym(2);
var Q: sym(3);
lmi c1: A*P + P*A' + Q < 0;
lmi c2: P > undefined_thing;
lmi c3: [P, *; *, P] > 0;
minimize tr(P);
//~ E0300 @5:9 shape mismatch in `+`: left is 2x2, right is 3x3
//~ E0200 @6:13 unknown name `undefined_thing`
//~ E0306 @7:13 `*` at block (1, 2) mirrors another `*`
