// [x, 1; 1, −x] ⪰ 0 needs x ≥ 0 and −x ≥ 0, so x = 0, and then the determinant is
// −1 < 0 (by hand). Certificate: Z = [1, −1/2; −1/2, 1] ⪰ 0 gives
// ⟨Z, M(x)⟩ = x − 1 − x = −1 for every x, impossible for a PSD M(x).
var x: scalar;
lmi m: [x, 1; 1, -x] >= 0;
