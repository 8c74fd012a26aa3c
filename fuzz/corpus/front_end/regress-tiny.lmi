var x: scalar;
minimize x;
lmi c: [5e-324*x, 0; 0, x] > 0;
lmi d: x < 1;
