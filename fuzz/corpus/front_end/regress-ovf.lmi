var x: scalar;
lmi c: 2*1e308*x > 0;
