// A strict LMI with a structurally zero diagonal entry can never hold (the paper's
// (23) written strictly without its -eps*I_N block).
var P: sym(2);
option margin = 1e-6;
lmi a: [P, zeros(2, 1); zeros(1, 2), 0] > 0;
minimize tr(P);
//~ W0008 @5:5 strict constraint `a` can never hold: its diagonal entry (3, 3) is structurally zero
