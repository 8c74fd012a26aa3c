// The H-infinity norm of a lightly damped resonance, G(s) = 1/(s^2 + 2*zeta*s + 1).
// By hand: |G(jw)| peaks at w = sqrt(1 - 2 zeta^2), value 1/(2 zeta sqrt(1 - zeta^2)),
// which is 2.065591 for zeta = 0.25 (the bounded real lemma's optimum g).
param zeta = 0.25;
param A = [0, 1; -1, -2*zeta];
param B = [0; 1];
param C = [1, 0];
var P: sym(2);
var g: scalar;
option margin = 1e-7;
minimize g;
lmi lyap: P > 0;
lmi brl: hinf(P*A, P*B, C, 0, g) < 0;
