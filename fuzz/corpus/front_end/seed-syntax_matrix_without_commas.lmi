// MATLAB-style matrix literal without commas.
param A = [1 2; 3 4];
var x: scalar;
minimize x;
//~ E0100 @2:14 expected `,`, `;`, `[`, `]` or an operator, found `2`
