// x ≥ 1 and x ≤ 0 cannot both hold. By hand, the multipliers w = (1, 1) on the rows
// x − 1 ≥ 0 and −x ≥ 0 sum to the contradiction 0 ≥ 1: an exact certificate.
var x: scalar;
lmi lo: x >= 1;
lmi hi: x <= 0;
