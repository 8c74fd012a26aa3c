// Issue 13: 1e-110·x ≥ 1 holds for x = 1e110 (by hand), so the problem is feasible;
// a certificate z = 1 excludes only the points with |x| < 1e110.
var x: scalar;
lmi c: 1e-110*x >= 1;
