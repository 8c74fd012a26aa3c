// The five-minute tour of README.md: every core construct of the language once.
// State-feedback stabilisation of a double integrator with a decay rate, written
// by hand (Y = P^-1, W = K Y), plus a few expressions for the tour.
param m = 1;                               // scalars, vectors and matrices
param A = [0, 1; 0, 0];                    // ',' joins horizontally, ';' vertically
param B = [0; 1/m];
param alpha = 0.5;                         // decay rate: Re(s) < -alpha
var Y: sym(2);                             // symmetric 2x2
var W: full(1, 2);                         // general 1x2
var t: scalar;
let AY = A*Y + B*W;                        // named expression with variables
lmi pos: [Y, *; eye(2), t*I] > 0;          // `*` mirrors, `I` takes its size from the block
lmi decay: He(AY) + 2*alpha*Y < 0;         // He(X) = X + X'
lmi bound: t <= 10;                        // 1x1 LMIs are scalar inequalities
minimize t + tr(Y);
option margin = 1e-6;
