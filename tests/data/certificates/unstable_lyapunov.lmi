// A = [1, 1; 0, -1] has the unstable eigenvalue 1, so no P > 0 has A'P + PA < 0.
// By hand: u = [1; 0] has A u = u, so the (1,1) entry of A'P + PA is
// u'(A'P + PA)u = 2·u'Pu = 2·P11, which must be < 0 while P11 > 0. Every certificate is singular: W = u u' on `lyap` and Z = A W + W A' =
// [2, 0; 0, 0] on `pos` give <Z, P> - <W, A'P + PA> = 0 for every P, and the only
// constants are zero, so the certificate rests on the strict blocks being nonzero
// (b'w = 0): the strict alternative, not a margin.
param A = [1, 1; 0, -1];
var P: sym(2);
lmi lyap: A'*P + P*A < 0;
lmi pos: P > 0;
