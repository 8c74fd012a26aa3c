// A MATLAB comment: `%` starts nothing here.
var P: sym(2);
% the Lyapunov matrix must be positive definite
lmi pos: P > 0;
//~ E0100 @3:1 expected a statement (`param`, `var`, `let`, `def`, `lmi`, `minimize`, `maximize`, `option`, `synth`) or more input, found `%`
