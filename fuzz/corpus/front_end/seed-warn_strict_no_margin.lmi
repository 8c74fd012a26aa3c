// Strict inequalities without an explicit margin option.
var P: sym(2);
lmi c: P > 0;
minimize tr(P);
//~ W0004 @3:5 1 strict inequality is imposed with the default relative margin 1e-6
